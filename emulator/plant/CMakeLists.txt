# SPDX-License-Identifier: MIT
# emulator/plant: everything above the physics interface (docs/devices.md, docs/scenarios.md):
# the paralysed legs, the suit's spring and power units, the shoe nodes, the accelerometer,
# the patient's arms and behaviour, the hoist, the scenario loader, the Plant runner, the
# recorder and the oracle. Engine-neutral: it talks to physics only through PhysicsBackend.
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(halemu_emu_plant
  src/firmware_fit.cpp
  src/noise.cpp
  src/passive_legs.cpp
  src/power_unit.cpp
  src/shoe.cpp
  src/accelerometer.cpp
  src/hoist.cpp
  src/patient.cpp
  src/patient_feedback.cpp
  src/fault_spec.cpp
  src/scenario.cpp
  src/scenario_patient.cpp
  src/scenario_bars.cpp
  src/hand_grip.cpp
  src/plant.cpp
  src/plant_hands.cpp
  src/wearer_body.cpp
  src/support_polygon.cpp
  src/oracle.cpp
  src/reaction_check.cpp
  src/recorder.cpp
  src/trace_units.cpp
  src/perturbation.cpp
)
target_include_directories(halemu_emu_plant PUBLIC include)
target_link_libraries(halemu_emu_plant PUBLIC halemu_emu_physics Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(halemu_emu_plant PRIVATE ${HALEMU_WARNINGS})
