# SPDX-License-Identifier: MIT

# --- plant (emulator/plant): models, scenario loader, Plant over the physics backend ---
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
