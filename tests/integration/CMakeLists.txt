# SPDX-License-Identifier: MIT
# Integration: the firmware core in the loop with the plant, in one process (no bus).
add_library(halemu_inprocess STATIC inprocess_link.cpp)
target_include_directories(halemu_inprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(halemu_inprocess PUBLIC halemu_emu_plant halemu_fw_core halemu_emu_app
                                              halemu_fw_params_file)
target_compile_options(halemu_inprocess PRIVATE ${HALEMU_WARNINGS})

# tuning tool: inprocess_run SCENARIO [ENGINE] [TRACE.csv]
add_executable(inprocess_run inprocess_run.cpp)
target_link_libraries(inprocess_run PRIVATE halemu_inprocess)

add_executable(closed_loop_test closed_loop_test.cpp)
target_link_libraries(closed_loop_test PRIVATE halemu_inprocess halemu_fw_platform GTest::gtest_main)
target_compile_options(closed_loop_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(closed_loop_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_add_tests(TARGET closed_loop_test TEST_LIST halemu_closed_loop_tests)
# The firmware against the 3-D wearer on ODE: the symmetric rise on the midline (issue 18)
add_executable(closed_loop_3d_test closed_loop_3d_test.cpp)
target_link_libraries(closed_loop_3d_test PRIVATE halemu_inprocess GTest::gtest_main)
target_compile_options(closed_loop_3d_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(closed_loop_3d_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_add_tests(TARGET closed_loop_3d_test TEST_LIST halemu_closed_loop_3d_tests)
set_tests_properties(${halemu_closed_loop_3d_tests} PROPERTIES LABELS "emulator;integration")
# The soak's cycle three times in-process (issue 9): phases, no fault, no posture drift
add_executable(soak_cycles_test soak_cycles_test.cpp)
target_link_libraries(soak_cycles_test PRIVATE halemu_inprocess GTest::gtest_main)
target_compile_options(soak_cycles_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(soak_cycles_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds"
  HALEMU_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
gtest_add_tests(TARGET soak_cycles_test TEST_LIST halemu_soak_cycles_tests)
set_tests_properties(${halemu_soak_cycles_tests} PROPERTIES LABELS "emulator;integration")
set_tests_properties(${halemu_closed_loop_tests} PROPERTIES LABELS "emulator;integration")
# fit_firmware: regenerates worlds/firmware/trial-patient.yaml
add_executable(fit_firmware fit_firmware.cpp)
target_link_libraries(fit_firmware PRIVATE halemu_emu_plant)
# Cross-cutting tests of the executables (label integration): bad input of every class
# against the real halemu and hal-firmware (docs/reliability.md).
add_executable(bad_input_test bad_input_test.cpp)
target_link_libraries(bad_input_test PRIVATE halemu::transport halemu_test_common
                      GTest::gtest_main)
target_compile_options(bad_input_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(bad_input_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FIRMWARE_BINARY="$<TARGET_FILE:hal-firmware>"
  HALEMU_PROTOCOL_DBC="${HALEMU_PROTOCOL_DBC}"
  HALEMU_DBC_CHECK="${PROJECT_SOURCE_DIR}/tests/bridge/dbc_check.py"
  HALEMU_TABLE_DUMP="$<TARGET_FILE:protocol_table_dump>")
add_dependencies(bad_input_test halemu hal-firmware protocol_table_dump)
gtest_discover_tests(bad_input_test PROPERTIES LABELS integration)

# The soak's short version (issue 9): two sit-stand-sit cycles of worlds/soak.yaml (58 s
# simulated, ~15 s here) in one lockstep run with hal-firmware: summary.json valid, no crash,
# both cycles completed, no deadline miss, no fault report, RSS of both processes flat within
# 10 % (tools/soak --smoke). Not in the sanitized
# tree: ASan's allocator keeps freed memory in quarantine, so RSS there says nothing.
add_test(NAME tools.soak_smoke
         COMMAND ${PROJECT_SOURCE_DIR}/tools/soak 2 --smoke --out ${CMAKE_CURRENT_BINARY_DIR}/soak-smoke
                 --halemu $<TARGET_FILE:halemu>)
set_tests_properties(tools.soak_smoke PROPERTIES LABELS integration TIMEOUT 240)

# tools/soak's drift rule and --analyze on hand-made series (issue 9): a pure trend fails,
# scatter without trend passes, a step fails, 3 cycles are inconclusive (docs/reliability.md)
add_test(NAME tools.soak_analysis
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/soak_analysis_test.py)
set_tests_properties(tools.soak_analysis PROPERTIES LABELS integration TIMEOUT 60)
