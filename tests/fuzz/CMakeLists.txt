# SPDX-License-Identifier: MIT
# Fuzz harnesses (docs/reliability.md). Each fuzz_<name>.cpp defines LLVMFuzzerTestOneInput
# and checks its properties by aborting. In every tree, fuzz_<name>_replay (with
# replay_main.cpp) runs the committed seeds and the regression inputs (crashes found, kept as
# tests): ctest fuzz.<name>. With HALEMU_FUZZ (clang, tools/build's build-san/), fuzz_<name>
# is the libFuzzer binary that tools/fuzz runs.
set(_fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_fuzz_libs_fw_can_receive halemu_fw_platform)
set(_fuzz_libs_bridge_codec halemu::protocol halemu::bus)
set(_fuzz_libs_scenario_loader halemu_emu_app halemu_emu_plant)
set(_fuzz_libs_fw_params halemu_fw_params_file)
# seed folders beyond seeds/<name>
set(_fuzz_extra_seeds_scenario_loader ${PROJECT_SOURCE_DIR}/worlds)

foreach(name fw_can_receive bridge_codec scenario_loader fw_params)
  add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${name}_replay PRIVATE ${_fuzz_libs_${name}})
  target_compile_options(fuzz_${name}_replay PRIVATE ${HALEMU_WARNINGS})
  add_test(NAME fuzz.${name}
           COMMAND fuzz_${name}_replay ${_fuzz_dir}/seeds/${name} ${_fuzz_dir}/regressions/${name}
                   ${_fuzz_extra_seeds_${name}})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz)
  if(HALEMU_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${_fuzz_libs_${name}})
    target_compile_options(fuzz_${name} PRIVATE ${HALEMU_WARNINGS} -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# coverage feedback from the code under test (the libraries the harnesses exercise)
if(HALEMU_FUZZ)
  foreach(lib halemu_protocol halemu_bus halemu_fw_platform halemu_fw_core
              halemu_fw_params_file halemu_emu_plant halemu_emu_app)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()
