# SPDX-License-Identifier: MIT
# emulator/app: the `halemu` command (halemu run, docs/running.md): the emulated CAN nodes
# around the plant's devices, the lockstep runner, the firmware child process and the run's
# outputs (docs/outputs.md). Depends on the plant and the bridge, never on firmware code.
find_package(CLI11 CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(halemu_emu_app
  src/nodes.cpp
  src/firmware_config.cpp
  src/child_process.cpp
  src/run.cpp
  src/campaign.cpp
)
target_include_directories(halemu_emu_app PUBLIC include)
target_link_libraries(halemu_emu_app PUBLIC halemu_emu_plant halemu_emu_report halemu_emu_faults
                                            halemu_fw_params_file
                                            halemu::transport halemu::bus
                                            halemu::protocol PRIVATE halemu_emu_json yaml-cpp)
target_compile_definitions(halemu_emu_app PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")
target_compile_options(halemu_emu_app PRIVATE ${HALEMU_WARNINGS})

add_executable(halemu src/main.cpp src/output_mode.cpp src/cli_run.cpp src/cli_compare.cpp src/cli_view.cpp
                      src/cli_bench.cpp src/cli_campaign.cpp)
target_link_libraries(halemu PRIVATE halemu_emu_app halemu_emu_compare CLI11::CLI11 yaml-cpp)
target_compile_definitions(halemu PRIVATE
  HALEMU_DEFAULT_TOLERANCES="${PROJECT_SOURCE_DIR}/worlds/compare/tolerances.yaml")
target_compile_options(halemu PRIVATE ${HALEMU_WARNINGS})
