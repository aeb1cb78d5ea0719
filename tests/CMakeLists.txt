# SPDX-License-Identifier: MIT
add_subdirectory(common)
add_subdirectory(firmware)
add_subdirectory(emulator)
add_subdirectory(bridge)
add_subdirectory(integration)
add_subdirectory(web)
add_subdirectory(perf)
add_subdirectory(fuzz)

add_subdirectory(tools)
