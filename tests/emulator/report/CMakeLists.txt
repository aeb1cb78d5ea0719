# SPDX-License-Identifier: MIT
# emulator/report: data extraction, pages, the live monitor's server (C++ side).
find_package(yaml-cpp REQUIRED)
add_executable(report_data_test report_data_test.cpp)
target_link_libraries(report_data_test PRIVATE halemu_emu_report yaml-cpp PkgConfig::HTTPLIB
                                               GTest::gtest_main)
target_compile_options(report_data_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(report_data_test PROPERTIES LABELS "emulator;report")
