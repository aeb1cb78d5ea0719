# SPDX-License-Identifier: MIT
# The firmware controller core: pure, freestanding-friendly, the same sources on the host and
# on the Cortex-M4F (firmware/arm/check_arm_build.sh builds them there).
set(HALEMU_FW_CORE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control_law.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/controller.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cop_loss.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/intention.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/link_resume.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/params.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/rise_fault.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/seated_hold.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sensing.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sensor_stage.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/step_context.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/supervisor.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/torque_loss.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/motion_torque.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/transfer_reference.cpp
  CACHE INTERNAL "firmware core sources (also cross-built for ARM)")
set(HALEMU_FW_CORE_FLAGS -fno-exceptions -fno-rtti -Wdouble-promotion
  CACHE INTERNAL "flags every build of the firmware core uses")

add_library(halemu_fw_core STATIC ${HALEMU_FW_CORE_SOURCES})
target_include_directories(halemu_fw_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(halemu_fw_core PUBLIC cxx_std_17)
target_compile_options(halemu_fw_core PRIVATE ${HALEMU_FW_CORE_FLAGS} ${HALEMU_WARNINGS}
  ${HALEMU_WERROR})
