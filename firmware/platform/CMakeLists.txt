# SPDX-License-Identifier: MIT
# The firmware's one narrow port layer (docs/firmware-process.md): decode of received frames
# into the core's Inputs, the frames the controller sends, the period loop (external SYNC or
# own timer), the monotonic clock and the watchdog. The only firmware code touching the world.
add_library(halemu_fw_platform STATIC
  src/input_collector.cpp
  src/output_scheduler.cpp
  src/period_loop.cpp
  src/clock.cpp
  src/watchdog.cpp)
target_include_directories(halemu_fw_platform PUBLIC include)
target_link_libraries(halemu_fw_platform PUBLIC halemu_fw_core halemu::protocol halemu::transport)
target_compile_options(halemu_fw_platform PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
