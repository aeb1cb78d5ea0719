# SPDX-License-Identifier: MIT
# Firmware core tests (label `firmware`) and the portability proof.
add_executable(fw_core_test
  core/model_test.cpp
  core/closed_loop_test.cpp
  core/arrival_test.cpp
  core/controller_test.cpp
  core/params_test.cpp
  core/phase_test.cpp
  core/reference_test.cpp
  core/rise_regulation_test.cpp
  core/sample_rate_test.cpp
  core/sensing_test.cpp
  core/supervisor_test.cpp
  core/link_resume_test.cpp
  core/rise_fault_test.cpp
  core/cop_loss_test.cpp
  core/startup_test.cpp
  core/seated_hold_test.cpp
)
target_link_libraries(fw_core_test PRIVATE halemu_fw_core GTest::gtest_main)
target_compile_options(fw_core_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(fw_core_test PROPERTIES LABELS firmware)

# phase 0's safe state in the closed loop: a seated population wearer with a phase-0 fault
# stays on the seat (the suit's knee spring held), and with every unit off he does not
add_test(NAME fw_seated_fault_hold_closed_loop
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/seated_fault_hold_check.py
                 $<TARGET_FILE:halemu> $<TARGET_FILE:hal-firmware>
                 ${CMAKE_CURRENT_SOURCE_DIR}/worlds/seated-fault-w004.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/seated-fault-hold)
set_tests_properties(fw_seated_fault_hold_closed_loop PROPERTIES
  LABELS "firmware;integration" PROCESSORS 2 TIMEOUT 600)

# the core cross-builds for a Cortex-M4F and pulls in no heap, exceptions or iostreams
set(_fw_check ${PROJECT_SOURCE_DIR}/firmware/arm/check_arm_build.sh)
add_test(NAME fw_core_arm_build
  COMMAND ${_fw_check} arm ${PROJECT_SOURCE_DIR}/firmware/core ${CMAKE_CURRENT_BINARY_DIR}/arm)
add_test(NAME fw_core_host_symbols COMMAND ${_fw_check} host $<TARGET_FILE:halemu_fw_core>)
add_test(NAME fw_core_symbol_checker_selftest COMMAND ${_fw_check} selftest)
set_tests_properties(fw_core_arm_build fw_core_host_symbols fw_core_symbol_checker_selftest
  PROPERTIES LABELS firmware)

# ---- hal-firmware: platform layer, parameter file, the process (owner: fwapp) ----
add_executable(fw_platform_test
  platform_input_collector_test.cpp
  platform_output_scheduler_test.cpp
  platform_watchdog_test.cpp
)
target_link_libraries(fw_platform_test PRIVATE halemu_fw_platform GTest::gtest_main)
target_compile_options(fw_platform_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(fw_platform_test PROPERTIES LABELS firmware)

add_executable(fw_app_test
  app_params_file_test.cpp
  app_process_test.cpp
)
target_link_libraries(fw_app_test PRIVATE halemu_fw_params_file halemu::transport
  GTest::gtest_main)
target_compile_options(fw_app_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(fw_app_test PRIVATE
  HALEMU_PARAMS_HEADER="${PROJECT_SOURCE_DIR}/firmware/core/include/halemu/fw/params.hpp"
  HALEMU_FIRMWARE_BINARY="$<TARGET_FILE:hal-firmware>")
add_dependencies(fw_app_test hal-firmware)
# natively without the SocketCAN instances, which can only run where vcan0 exists (below)
add_test(NAME fw_app.native COMMAND fw_app_test --gtest_filter=-Transports/ProcessTest.*/socketcan)
set_tests_properties(fw_app.native PROPERTIES LABELS firmware TIMEOUT 300)
# the same process tests on a real SocketCAN vcan0 (natively or in user-mode Linux)
add_test(NAME fw_app.process_socketcan
         COMMAND ${PROJECT_SOURCE_DIR}/tests/bridge/run_with_vcan.sh
                 $<TARGET_FILE:fw_app_test> --gtest_filter=Transports/ProcessTest.*/socketcan)
set_tests_properties(fw_app.process_socketcan PROPERTIES LABELS firmware
                     ENVIRONMENT HALEMU_SOCKETCAN=require SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                     TIMEOUT 300)
