# SPDX-License-Identifier: MIT
add_subdirectory(core)
add_subdirectory(platform)
add_subdirectory(app)
