# SPDX-License-Identifier: MIT
add_subdirectory(protocol)
add_subdirectory(timing)
add_subdirectory(transport)
