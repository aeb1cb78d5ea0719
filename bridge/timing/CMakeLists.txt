# SPDX-License-Identifier: MIT
# Pure host C++ (no I/O, no clock): the bridge's frame type, candump text format, bus
# profiles, frame lengths on the wire, the bus timing model and the protocol's bus budget.
add_library(halemu_bus STATIC src/frame.cpp src/bus_timing.cpp src/bus_budget.cpp
                              src/error_confinement.cpp
                              src/bus_faults.cpp)
target_include_directories(halemu_bus PUBLIC include)
target_link_libraries(halemu_bus PUBLIC halemu::protocol)
target_compile_options(halemu_bus PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
add_library(halemu::bus ALIAS halemu_bus)

# Prints the bus budget of a profile as Markdown (docs/protocol.md embeds its output).
add_executable(halemu-bus-budget src/bus_budget_main.cpp)
target_link_libraries(halemu-bus-budget PRIVATE halemu::bus)
target_compile_options(halemu-bus-budget PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
target_compile_definitions(halemu-bus-budget PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")
