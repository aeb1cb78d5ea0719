# SPDX-License-Identifier: MIT
# Performance: allocation tests (label "firmware"), the firmware Step benchmark (Google
# Benchmark) and the driver tools/bench-callgrind counts instructions with. docs/performance.md.

# zero heap allocations in the firmware's steady state (core Step, hal-firmware's loop)
add_executable(perf_firmware_alloc_test firmware_alloc_test.cpp)
target_link_libraries(perf_firmware_alloc_test PRIVATE halemu_fw_platform halemu_fw_core
  GTest::gtest_main)
target_compile_options(perf_firmware_alloc_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(perf_firmware_alloc_test PROPERTIES LABELS firmware)
