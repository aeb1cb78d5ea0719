# SPDX-License-Identifier: MIT
# hal-firmware: main() and the parameter file (yaml-cpp, CLI11). Links only the core, the
# codec and the transports (through the platform layer): no emulator code.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(halemu_fw_params_file STATIC src/params_file.cpp)
target_include_directories(halemu_fw_params_file PUBLIC include)
target_link_libraries(halemu_fw_params_file PUBLIC halemu_fw_core PRIVATE yaml-cpp)
target_compile_options(halemu_fw_params_file PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})

add_executable(hal-firmware src/main.cpp)
target_link_libraries(hal-firmware PRIVATE halemu_fw_platform halemu_fw_params_file CLI11::CLI11)
target_compile_options(hal-firmware PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
target_compile_definitions(hal-firmware PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")
