# SPDX-License-Identifier: MIT
# Emulator tests. Physics (owned by the physics engineer): the body description and the
# engine-truth tests of each backend, label "emulator" + "physics".
add_executable(halemu_emulator_physics_test
  physics_body_test.cpp
  physics_backend_test.cpp
)
target_link_libraries(halemu_emulator_physics_test PRIVATE halemu_emu_physics GTest::gtest_main)
target_compile_options(halemu_emulator_physics_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(halemu_emulator_physics_test PRIVATE
  HALEMU_BODY_URDF="${HALEMU_BODY_URDF}")
# gtest_add_tests (source scan) rather than gtest_discover_tests: the latter flattens a
# two-label list into "LABELS emulator physics" (CMake 3.25), losing "physics"
gtest_add_tests(TARGET halemu_emulator_physics_test TEST_LIST halemu_physics_tests)
set_tests_properties(${halemu_physics_tests} PROPERTIES LABELS "emulator;physics")

# Steps per second of the plant alone (not a test; run by hand, see docs/model.md).
add_executable(physics_bench physics_bench.cpp)
target_link_libraries(physics_bench PRIVATE halemu_emu_physics)
target_compile_options(physics_bench PRIVATE ${HALEMU_WARNINGS})

# --- plant tests (emulator/plant engineer) below this line ---
# emulator/plant: models, scenario loader, Plant over the physics backend.
add_executable(plant_models_test
  plant_passive_legs_test.cpp
  plant_power_unit_test.cpp
  plant_devices_test.cpp
  plant_patient_test.cpp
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
gtest_discover_tests(plant_world_test PROPERTIES LABELS emulator)
