# SPDX-License-Identifier: MIT
add_subdirectory(physics)
add_subdirectory(plant)
add_subdirectory(faults)
add_subdirectory(app)
