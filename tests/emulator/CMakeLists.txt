# SPDX-License-Identifier: MIT
# Emulator tests. Physics (owned by the physics engineer): the body description and the
# engine-truth tests of each backend, label "emulator" + "physics".
add_executable(halemu_emulator_physics_test
  physics_body_test.cpp
)
target_link_libraries(halemu_emulator_physics_test PRIVATE halemu_emu_physics GTest::gtest_main)
target_compile_options(halemu_emulator_physics_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(halemu_emulator_physics_test PRIVATE
  HALEMU_BODY_URDF="${HALEMU_BODY_URDF}")
# gtest_add_tests (source scan) rather than gtest_discover_tests: the latter flattens a
# two-label list into "LABELS emulator physics" (CMake 3.25), losing "physics"
gtest_add_tests(TARGET halemu_emulator_physics_test TEST_LIST halemu_physics_tests)
set_tests_properties(${halemu_physics_tests} PROPERTIES LABELS "emulator;physics")

# The URDF writer (tinyxml2): the same loaded model as the string writer's, visuals for viewers
pkg_check_modules(TINYXML2_TEST REQUIRED IMPORTED_TARGET tinyxml2)
add_executable(physics_urdf_writer_test physics_urdf_writer_test.cpp)
target_link_libraries(physics_urdf_writer_test PRIVATE halemu_emu_physics PkgConfig::TINYXML2_TEST
                      GTest::gtest_main)
target_compile_options(physics_urdf_writer_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(physics_urdf_writer_test PRIVATE
  HALEMU_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_add_tests(TARGET physics_urdf_writer_test TEST_LIST halemu_urdf_writer_tests)
set_tests_properties(${halemu_urdf_writer_tests} PROPERTIES LABELS "emulator;physics")

# Physics alone, both engines side by side (Google Benchmark; not a test; docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(physics_bench physics_bench.cpp)
target_link_libraries(physics_bench PRIVATE halemu_emu_physics benchmark::benchmark)
target_compile_options(physics_bench PRIVATE ${HALEMU_WARNINGS})

# Engine conformance: the same engine-truth checks for every engine ("bullet", "ode",
# "mujoco"; value-parameterised), the cross-engine comparisons, and the floating root's
# checks (the side-by-side speed of the engines is physics_bench above).
add_executable(halemu_emulator_physics_engine_test physics_engine_conformance_test.cpp
  physics_floating_root_test.cpp)
target_link_libraries(halemu_emulator_physics_engine_test PRIVATE halemu_emu_physics
  halemu_emu_plant GTest::gtest_main)
target_compile_options(halemu_emulator_physics_engine_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(halemu_emulator_physics_engine_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_add_tests(TARGET halemu_emulator_physics_engine_test TEST_LIST halemu_engine_tests)
set_tests_properties(${halemu_engine_tests} PROPERTIES LABELS "emulator;physics")

# The 3-D body (issue 18): analytic 3-D engine checks and the body's own checks, on the
# engines with a floating root (ODE, MuJoCo)
add_executable(halemu_emulator_physics_3d_test physics_3d_analytic_test.cpp
  physics_3d_body_test.cpp)
target_link_libraries(halemu_emulator_physics_3d_test PRIVATE halemu_emu_physics GTest::gtest_main)
target_compile_options(halemu_emulator_physics_3d_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(halemu_emulator_physics_3d_test PRIVATE
  HALEMU_BODY3D_URDF="${PROJECT_SOURCE_DIR}/worlds/body/trial-patient-3d.urdf")
gtest_add_tests(TARGET halemu_emulator_physics_3d_test TEST_LIST halemu_physics_3d_tests)
set_tests_properties(${halemu_physics_3d_tests} PROPERTIES LABELS "emulator;physics")
# its cost beside the planar body's (Google Benchmark; not a test)
add_executable(physics_3d_bench physics_3d_bench.cpp)
target_link_libraries(physics_3d_bench PRIVATE halemu_emu_physics benchmark::benchmark)
target_compile_options(physics_3d_bench PRIVATE ${HALEMU_WARNINGS})

# The clinical trial on MuJoCo with the real firmware process: halemu run exits 0 only when
# every verdict passes (docs/engines.md, "The clinical trial on MuJoCo"); the firmware's
# wall-clock monitors widened as in clinical_trial_run_test.sh (a loaded host is not a lost
# emulator; lockstep keeps the run deterministic)
add_test(NAME emulator.clinical_trial_mujoco
         COMMAND halemu run ${PROJECT_SOURCE_DIR}/worlds/clinical-trial.yaml --backend mujoco
                 --bus userspace --firmware $<TARGET_FILE:hal-firmware>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/clinical-trial-mujoco --no-progress -q
                 --firmware-sync-timeout-ms=2000 --firmware-arg=--watchdog-ms=5000)
set_tests_properties(emulator.clinical_trial_mujoco PROPERTIES LABELS "emulator;physics"
                     TIMEOUT 300)

# --- plant tests (emulator/plant engineer) below this line ---
# emulator/plant: models, scenario loader, Plant over the physics backend.
add_executable(plant_models_test
  plant_passive_legs_test.cpp
  plant_power_unit_test.cpp
  plant_devices_test.cpp
  plant_patient_test.cpp
  plant_patient_feedback_test.cpp
  plant_scenario_test.cpp
)
target_link_libraries(plant_models_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_models_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(plant_models_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(plant_models_test PROPERTIES LABELS emulator)

# emulator/plant over the real Bullet backend.
add_executable(plant_world_test plant_world_test.cpp)
target_link_libraries(plant_world_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_world_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(plant_world_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(plant_world_test PROPERTIES LABELS emulator)

# The Plant with the 3-D wearer on ODE (issue 18)
add_executable(plant_3d_test plant_3d_test.cpp)
target_link_libraries(plant_3d_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_3d_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(plant_3d_test PROPERTIES LABELS emulator)

# The oracle's seat-catch and landing rules on hand-made truth (issue 9)
add_executable(oracle_test oracle_test.cpp)
target_link_libraries(oracle_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(oracle_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(oracle_test PROPERTIES LABELS emulator)

# The 3-D oracle: support polygon and fall to the side on hand-built geometries (issue 18)
add_executable(plant_hands_test plant_hands_test.cpp)
target_link_libraries(plant_hands_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_hands_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(plant_hands_test PROPERTIES LABELS emulator)

add_executable(plant_asymmetric_test plant_asymmetric_test.cpp)
target_link_libraries(plant_asymmetric_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_asymmetric_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(plant_asymmetric_test PROPERTIES LABELS emulator)

add_executable(oracle_3d_test oracle_3d_test.cpp)
target_link_libraries(oracle_3d_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(oracle_3d_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(oracle_3d_test PROPERTIES LABELS emulator)

# --- halemu run (emulator/app engineer) below this line ---
# The emulated CAN nodes, the firmware config, and whole `halemu run`s against a stand-in
# controller (run_fake_controller: bridge only, never the firmware core).
add_executable(run_fake_controller run_fake_controller.cpp)
target_link_libraries(run_fake_controller PRIVATE halemu::transport halemu::protocol)
target_compile_options(run_fake_controller PRIVATE ${HALEMU_WARNINGS})

find_package(yaml-cpp REQUIRED)
add_executable(run_app_test run_nodes_test.cpp run_halemu_test.cpp run_cli_options_test.cpp)
target_link_libraries(run_app_test PRIVATE halemu_emu_app halemu_test_common yaml-cpp halemu_emu_json
                      GTest::gtest_main)
target_compile_options(run_app_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(run_app_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FAKE_CONTROLLER="$<TARGET_FILE:run_fake_controller>"
  HALEMU_RUN_SUMMARY_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/run_summary_check.py"
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
add_dependencies(run_app_test halemu run_fake_controller)
gtest_discover_tests(run_app_test PROPERTIES LABELS emulator)

# The units halemu run is built from (emulator/app/src: run_files, run_recording,
# firmware_link, fault_schedule), each on its own.
add_executable(run_units_test run_units_test.cpp placement_choice_test.cpp)
target_include_directories(run_units_test PRIVATE ${PROJECT_SOURCE_DIR}/emulator/app/src)
target_link_libraries(run_units_test PRIVATE halemu_emu_app halemu_emu_json halemu_test_common
                      GTest::gtest_main)
target_compile_options(run_units_test PRIVATE ${HALEMU_WARNINGS})
gtest_discover_tests(run_units_test PROPERTIES LABELS emulator)

# The same over SocketCAN on a real vcan0 (natively or in user-mode Linux via tools/with-vcan),
# compared byte for byte with the userspace run. Fails, not skips, where UML exists.
add_test(NAME emulator.run_socketcan
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_socketcan_test.sh $<TARGET_FILE:halemu>
                 $<TARGET_FILE:run_fake_controller> ${CMAKE_CURRENT_SOURCE_DIR}/run_summary_check.py
                 ${PROJECT_SOURCE_DIR}/tools/with-vcan)
set_tests_properties(emulator.run_socketcan PROPERTIES LABELS emulator SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE TIMEOUT 300)

# Issue 4's acceptance: the clinical trial with the real hal-firmware process, all verdicts
# passing, over the userspace bus and over SocketCAN (vcan0 in user-mode Linux here: ~3 min)
foreach(mode userspace socketcan)
  add_test(NAME emulator.clinical_trial_${mode}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clinical_trial_run_test.sh ${mode}
                   $<TARGET_FILE:halemu> $<TARGET_FILE:hal-firmware> ${PROJECT_SOURCE_DIR}/worlds
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_summary_check.py ${PROJECT_SOURCE_DIR}/tools/with-vcan)
endforeach()
set_tests_properties(emulator.clinical_trial_userspace PROPERTIES LABELS "emulator;acceptance"
                     TIMEOUT 300)
set_tests_properties(emulator.clinical_trial_socketcan PROPERTIES LABELS "emulator;acceptance"
                     SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
# The bus goes away and comes back (issue 9): vcan0 down for 1 s and up again during a lockstep
# run with hal-firmware, in user-mode Linux (root there); both sides report it, no motion
# resumes, outputs complete (run_bus_down_test.sh, bus_down_check.py). ~30 s.
add_test(NAME emulator.run_bus_down
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bus_down_test.sh $<TARGET_FILE:halemu>
                 $<TARGET_FILE:hal-firmware> ${CMAKE_CURRENT_SOURCE_DIR}/run_summary_check.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/bus_down_check.py
                 ${PROJECT_SOURCE_DIR}/tests/bridge/run_with_vcan.sh)
# The check's other side: a stand-in controller that carries on through the loss and commands
# torque once the bus is back is caught (motion_resumed).
add_test(NAME emulator.run_bus_down_resuming
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_bus_down_test.sh $<TARGET_FILE:halemu>
                 $<TARGET_FILE:run_fake_controller> ${CMAKE_CURRENT_SOURCE_DIR}/run_summary_check.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/bus_down_check.py
                 ${PROJECT_SOURCE_DIR}/tests/bridge/run_with_vcan.sh resuming)
set_tests_properties(emulator.run_bus_down emulator.run_bus_down_resuming PROPERTIES
                     LABELS emulator SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 300)

# --- halemu compare (compare engineer) below this line ---
# The comparison arithmetic on synthetic traces, tolerance / trace / summary reading, the
# seeded perturbations, and `halemu compare` end to end against the stand-in controller.
add_executable(compare_test compare_test.cpp plant_perturbation_test.cpp compare_cli_test.cpp)
target_link_libraries(compare_test PRIVATE halemu_emu_compare halemu_emu_json halemu_test_common yaml-cpp
                      GTest::gtest_main)
target_compile_options(compare_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(compare_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FAKE_CONTROLLER="$<TARGET_FILE:run_fake_controller>"
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
add_dependencies(compare_test halemu run_fake_controller)
gtest_discover_tests(compare_test PROPERTIES LABELS emulator)

# Issue 5's cross-engine test: clinical-trial on Bullet and ODE with the real firmware
# (8 runs of 34 s simulated, 2 at once: ~2 min on 2 cores).
add_executable(compare_clinical_trial_test compare_clinical_trial_test.cpp)
target_link_libraries(compare_clinical_trial_test PRIVATE halemu_emu_json GTest::gtest_main)
target_compile_options(compare_clinical_trial_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(compare_clinical_trial_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FIRMWARE="$<TARGET_FILE:hal-firmware>"
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
add_dependencies(compare_clinical_trial_test halemu hal-firmware)
gtest_add_tests(TARGET compare_clinical_trial_test TEST_LIST halemu_compare_ct_tests)
set_tests_properties(${halemu_compare_ct_tests} PROPERTIES LABELS "emulator;physics"
                     TIMEOUT 900)
# Issue 5's acceptance: both engines pass every verdict of the trial and agree within the
# default tolerances (~30 s of wall time on 2 cores). Disabled until ODE's planar root was
# rebuilt without light helper bodies (docs/engines.md, section 4).
# --- the command line's output modes (issue 7): --json parses and matches the files, --quiet
# prints nothing on success, every option's default in the help (process level, Python's
# strict JSON parser; against the stand-in controller)
add_test(NAME emulator.cli_output_modes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_check.py
                 $<TARGET_FILE:halemu> $<TARGET_FILE:run_fake_controller>)
set_tests_properties(emulator.cli_output_modes PROPERTIES LABELS "emulator;report" TIMEOUT 300)
# `halemu view` on a comparison's folder (two and three engines), a campaign's and a
# population's (issue 24), each made against the stand-in controller
add_test(NAME emulator.view_folders
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/view_folders_check.py
                 $<TARGET_FILE:halemu> $<TARGET_FILE:run_fake_controller>)
set_tests_properties(emulator.view_folders PROPERTIES LABELS "emulator;report" PROCESSORS 2
                     TIMEOUT 600)
add_subdirectory(report)
# --- fault injection (emulator/faults) ---
add_subdirectory(faults)

# The start builder over perturbed starts and seat positions (issue 19).
add_executable(plant_start_test plant_start_test.cpp)
target_link_libraries(plant_start_test PRIVATE halemu_emu_plant GTest::gtest_main)
target_compile_options(plant_start_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(plant_start_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(plant_start_test PROPERTIES LABELS emulator)

# halemu population: the population file and its sampling (issue 19).
add_executable(population_test population_test.cpp)
target_link_libraries(population_test PRIVATE halemu_emu_app GTest::gtest_main)
target_compile_options(population_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(population_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(population_test PROPERTIES LABELS emulator)

# Every start posture of a population's wearers buildable and inside the firmware's seated
# window (issue 19).
add_executable(population_start_test population_start_test.cpp)
target_link_libraries(population_start_test PRIVATE halemu_emu_app halemu_fw_core GTest::gtest_main)
target_compile_options(population_start_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(population_start_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(population_start_test PROPERTIES LABELS emulator)

# With the suit inert (the firmware never enables it), no wearer of the population throws
# himself off the seat while conveying his wish to stand (issue 19).
add_executable(patient_inert_suit_test patient_inert_suit_test.cpp)
target_link_libraries(patient_inert_suit_test PRIVATE halemu_emu_app GTest::gtest_main)
target_compile_options(patient_inert_suit_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(patient_inert_suit_test PRIVATE
  HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(patient_inert_suit_test PROPERTIES LABELS emulator)
