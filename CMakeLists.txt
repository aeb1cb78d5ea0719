# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(halemu LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HALEMU_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(HALEMU_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Strict warnings everywhere; firmware and bridge targets add -Werror on top (see their CMakeLists).
set(HALEMU_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
set(HALEMU_WERROR -Werror)

find_package(PkgConfig REQUIRED)
find_package(GTest REQUIRED)
include(CTest)
include(GoogleTest)

# Directory ownership (dependency direction: firmware core and protocol depend on nothing;
# the firmware app on those two; the emulator on the bridge, never on firmware internals).
add_subdirectory(bridge)
add_subdirectory(firmware)
add_subdirectory(emulator)
add_subdirectory(tests)
