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
  src/run_files.cpp
  src/run_recording.cpp
  src/run_lockstep.cpp
  src/run_heard.cpp
  src/run_realtime.cpp
  src/run_summary.cpp
  src/firmware_link.cpp
  src/fault_schedule.cpp
  src/batch.cpp
  src/batch_junit.cpp
  src/slurm.cpp
  src/slurm_batch.cpp
  src/campaign_matrix.cpp
  src/campaign_outputs.cpp
  src/campaign_run.cpp
  src/cpu_placement.cpp
  src/placement_choice.cpp
  src/population.cpp
  src/population_run.cpp
  src/population_batch.cpp
  src/population_merge.cpp
)
target_include_directories(halemu_emu_app PUBLIC include)
target_link_libraries(halemu_emu_app PUBLIC halemu_emu_plant halemu_emu_report halemu_emu_faults
                                            halemu_fw_params_file
                                            halemu::transport halemu::bus
                                            halemu::protocol halemu_emu_log
                                     PRIVATE halemu_emu_json yaml-cpp)
target_compile_definitions(halemu_emu_app PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")
target_compile_options(halemu_emu_app PRIVATE ${HALEMU_WARNINGS})

add_executable(halemu src/main.cpp src/output_mode.cpp src/cli_run.cpp src/cli_compare.cpp src/cli_view.cpp
                      src/cli_bench.cpp src/cli_campaign.cpp src/trace_units_file.cpp
                      src/cli_export.cpp src/mcap_export.cpp
                      src/cli_population.cpp)
target_link_libraries(halemu PRIVATE halemu_emu_app halemu_emu_compare halemu_emu_json halemu_emu_log CLI11::CLI11
                                     yaml-cpp)
target_compile_definitions(halemu PRIVATE
  HALEMU_DEFAULT_TOLERANCES="${PROJECT_SOURCE_DIR}/worlds/compare/tolerances.yaml"
  HALEMU_NODE_PATH="${HALEMU_NODE}" HALEMU_MCAP_WRITER_PATH="${HALEMU_MCAP_WRITER}")
# halemu export mcap: the URDF's joints read with tinyxml2
pkg_check_modules(TINYXML2_APP REQUIRED IMPORTED_TARGET tinyxml2)
target_link_libraries(halemu PRIVATE PkgConfig::TINYXML2_APP halemu_emu_physics)
target_compile_options(halemu PRIVATE ${HALEMU_WARNINGS})
