# SPDX-License-Identifier: MIT
# emulator/faults: fault injection (docs/faults.md): the injector behind the plant's device
# hooks and the bus fault stages, the judge of the firmware's reactions (safety.md), and the
# campaign runner (halemu campaign). Depends on the plant and the bridge, never on firmware.
find_package(yaml-cpp REQUIRED)
add_library(halemu_emu_faults
  src/fault_injector.cpp
  src/fault_judge.cpp
)
target_include_directories(halemu_emu_faults PUBLIC include)
target_link_libraries(halemu_emu_faults PUBLIC halemu_emu_plant halemu::bus halemu::protocol
                                        PRIVATE yaml-cpp)
target_compile_options(halemu_emu_faults PRIVATE ${HALEMU_WARNINGS})
