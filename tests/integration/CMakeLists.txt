# SPDX-License-Identifier: MIT
# Cross-cutting tests of the executables (label integration): bad input of every class
# against the real halemu and hal-firmware (docs/robustness.md).
add_executable(bad_input_test bad_input_test.cpp)
target_link_libraries(bad_input_test PRIVATE halemu::transport GTest::gtest_main)
target_compile_options(bad_input_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(bad_input_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FIRMWARE_BINARY="$<TARGET_FILE:hal-firmware>"
  HALEMU_PROTOCOL_DBC="${HALEMU_PROTOCOL_DBC}"
  HALEMU_DBC_CHECK="${PROJECT_SOURCE_DIR}/tests/bridge/dbc_check.py"
  HALEMU_TABLE_DUMP="$<TARGET_FILE:protocol_table_dump>")
add_dependencies(bad_input_test halemu hal-firmware protocol_table_dump)
gtest_discover_tests(bad_input_test PROPERTIES LABELS integration)
