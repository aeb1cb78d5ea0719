# SPDX-License-Identifier: MIT
# Host-only CAN transports behind one Port API: SocketCAN (the only code that includes
# <linux/can.h>), the userspace bus (hub on a Unix SOCK_SEQPACKET socket) and an in-process
# loopback; OpenPort() picks one from an interface string ("auto" chooses).
find_package(Threads REQUIRED)
add_library(halemu_transport STATIC src/port.cpp src/socketcan_port.cpp src/userspace_bus.cpp
                                    src/loopback.cpp src/shm_bus.cpp)
target_include_directories(halemu_transport PUBLIC include)
target_link_libraries(halemu_transport PUBLIC halemu::bus Threads::Threads)
target_compile_options(halemu_transport PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
add_library(halemu::transport ALIAS halemu_transport)

# halemu-bus-hub PATH [--log FILE]: runs a userspace bus hub in the foreground (for running
# the firmware and the emulator as separate processes by hand).
add_executable(halemu-bus-hub src/bus_hub_main.cpp)
target_link_libraries(halemu-bus-hub PRIVATE halemu::transport)
target_compile_options(halemu-bus-hub PRIVATE ${HALEMU_WARNINGS} ${HALEMU_WERROR})
target_compile_definitions(halemu-bus-hub PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")
