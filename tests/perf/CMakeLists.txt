# SPDX-License-Identifier: MIT
# Performance: allocation tests (label "firmware"), the firmware Step benchmark (Google
# Benchmark) and the driver tools/bench-callgrind counts instructions with. docs/performance.md.

# zero heap allocations in the firmware's steady state (core Step, hal-firmware's loop)
add_executable(perf_firmware_alloc_test firmware_alloc_test.cpp)
target_link_libraries(perf_firmware_alloc_test PRIVATE halemu_fw_platform halemu_fw_core
  GTest::gtest_main)
target_compile_options(perf_firmware_alloc_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(perf_firmware_alloc_test PROPERTIES LABELS firmware)

# fw::Step per call over a recorded cycle (Google Benchmark; not a test)
find_package(benchmark REQUIRED)
add_executable(firmware_step_bench firmware_step_bench.cpp)
target_link_libraries(firmware_step_bench PRIVATE halemu_fw_core benchmark::benchmark)
target_compile_options(firmware_step_bench PRIVATE ${HALEMU_WARNINGS})

# the same cycle under callgrind: instructions per Step call (tools/bench-callgrind)
add_executable(firmware_step_count firmware_step_count.cpp)
target_link_libraries(firmware_step_count PRIVATE halemu_fw_core)
target_compile_options(firmware_step_count PRIVATE ${HALEMU_WARNINGS})

# the loop with no bus: firmware core in-process against the plant (not a test)
add_executable(inprocess_bench inprocess_bench.cpp)
target_link_libraries(inprocess_bench PRIVATE halemu_inprocess)
target_compile_options(inprocess_bench PRIVATE ${HALEMU_WARNINGS})

# the printf-free formatters of can.log and trace.csv write what printf writes
add_executable(perf_format_equivalence_test format_equivalence_test.cpp)
target_link_libraries(perf_format_equivalence_test PRIVATE halemu::bus halemu_emu_plant halemu_emu_json GTest::gtest_main)
target_compile_options(perf_format_equivalence_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(perf_format_equivalence_test PROPERTIES LABELS emulator)
