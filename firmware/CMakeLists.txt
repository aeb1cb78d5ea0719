# SPDX-License-Identifier: MIT
add_subdirectory(core)
add_subdirectory(app)
