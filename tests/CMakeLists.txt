# SPDX-License-Identifier: MIT
add_subdirectory(common)
add_subdirectory(firmware)
add_subdirectory(emulator)
add_subdirectory(bridge)
add_subdirectory(integration)
add_subdirectory(web)
add_subdirectory(perf)
add_subdirectory(fuzz)

# every binary answers --version with the project version
add_test(NAME tools.version_flag
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/version_check.py ${PROJECT_VERSION}
                 $<TARGET_FILE:halemu> $<TARGET_FILE:hal-firmware>
                 $<TARGET_FILE:halemu-bus-budget> $<TARGET_FILE:halemu-bus-hub>
                 $<TARGET_FILE:write_body_urdf>)
