# SPDX-License-Identifier: MIT
# What the tests that start the real executables share: starting a process with its output
# in files (and a Ctrl-C on cue), reading and writing files, a fresh temporary folder.
add_library(halemu_test_common STATIC process.cpp)
target_include_directories(halemu_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(halemu_test_common PRIVATE ${HALEMU_WARNINGS})
