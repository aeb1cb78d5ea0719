# SPDX-License-Identifier: MIT
# emulator/report: data extraction, pages, the live monitor's server (C++ side).
add_executable(report_data_test report_data_test.cpp)
target_link_libraries(report_data_test PRIVATE halemu_emu_report halemu_emu_json PkgConfig::HTTPLIB
                                               GTest::gtest_main)
target_compile_options(report_data_test PRIVATE ${HALEMU_WARNINGS})
# gtest_add_tests (source scan): gtest_discover_tests flattens a two-label list (CMake 3.25)
gtest_add_tests(TARGET report_data_test TEST_LIST halemu_report_tests)
set_tests_properties(${halemu_report_tests} PROPERTIES LABELS "emulator;report")
