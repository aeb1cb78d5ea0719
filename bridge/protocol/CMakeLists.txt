# SPDX-License-Identifier: MIT
# The bus protocol: freestanding codec (also compiled into the firmware for the Cortex-M4F:
# no heap, no exceptions, no RTTI, no iostream). halemu.dbc is the contract; the codec's table
# is checked against it by tests/bridge (dbc_check.py).
add_library(halemu_protocol STATIC src/codec.cpp src/table.cpp)
target_include_directories(halemu_protocol PUBLIC include)
target_compile_options(halemu_protocol PRIVATE -fno-exceptions -fno-rtti ${HALEMU_WARNINGS}
                                                ${HALEMU_WERROR})
add_library(halemu::protocol ALIAS halemu_protocol)

# Paths other parts need: the DBC itself and the codec sources (for cross builds).
set(HALEMU_PROTOCOL_DBC ${CMAKE_CURRENT_SOURCE_DIR}/halemu.dbc CACHE INTERNAL "halemu DBC")
set(HALEMU_PROTOCOL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/codec.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/src/table.cpp CACHE INTERNAL "halemu protocol sources")
set(HALEMU_PROTOCOL_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include CACHE INTERNAL
    "halemu protocol include directory")
