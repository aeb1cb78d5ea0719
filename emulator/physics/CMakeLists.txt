# SPDX-License-Identifier: MIT
# emulator/physics: the body description (BodyParams -> URDF -> BodyModel) and the physics
# backends behind halemu/emu/physics_backend.hpp. Bullet in double precision ONLY
# (bullet-float64): the plain "bullet" module is single precision and mixing corrupts memory.
find_package(Eigen3 REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)  # the URDF writer
# ODE: Debian's libode-dev is the double-precision build (ode.pc precision=dDOUBLE); the
# backend refuses anything else at compile time (dDOUBLE) and at run time.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_get_variable(ODE_PRECISION ode precision)
if(NOT ODE_PRECISION STREQUAL "dDOUBLE")
  message(FATAL_ERROR "halemu needs ODE in double precision; ode.pc says precision=${ODE_PRECISION}")
endif()

# MuJoCo: Debian's libmujoco-dev 2.2.2 (double precision: mjtnum.h defines mjUSEDOUBLE). Its
# CMake package (mujoco::mujoco) lists /usr/include/libqhull_r/, which the package does not
# install, and CMake refuses the target; the header and the library are found directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
add_library(halemu_mujoco INTERFACE)
target_include_directories(halemu_mujoco SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(halemu_mujoco INTERFACE ${MUJOCO_LIBRARY})

add_library(halemu_emu_physics
  src/body_urdf.cpp
  src/body_model.cpp
  src/body3d_urdf.cpp
  src/body3d_model.cpp
  src/urdf_loading.cpp
  src/backend.cpp
  src/bullet_backend.cpp
  src/bullet_floating.cpp
  src/ode_backend.cpp
  src/mujoco_mjcf.cpp
  src/mujoco_backend.cpp
)
target_include_directories(halemu_emu_physics PUBLIC include PRIVATE src)
target_link_libraries(halemu_emu_physics
  PUBLIC Eigen3::Eigen
  PRIVATE PkgConfig::BULLET PkgConfig::URDFDOM PkgConfig::ODE PkgConfig::TINYXML2 halemu_mujoco)
target_compile_options(halemu_emu_physics PRIVATE ${HALEMU_WARNINGS})
# the Bullet headers trip -Wshadow/-Wconversion; keep them out of our warnings
get_target_property(_bullet_inc PkgConfig::BULLET INTERFACE_INCLUDE_DIRECTORIES)
set_property(TARGET PkgConfig::BULLET PROPERTY INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_bullet_inc}")

# the checked-in body of the trial patient, for tests and the world files
set(HALEMU_BODY_URDF "${PROJECT_SOURCE_DIR}/worlds/body/trial-patient.urdf" CACHE INTERNAL "")

# regenerate worlds/body/trial-patient.urdf: build/emulator/physics/write_body_urdf > worlds/body/trial-patient.urdf
add_executable(write_body_urdf tools/write_body_urdf.cpp)
target_link_libraries(write_body_urdf PRIVATE halemu_emu_physics)
target_compile_options(write_body_urdf PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(write_body_urdf PRIVATE HALEMU_VERSION="${PROJECT_VERSION}")

# side-view drawing of the model: build/emulator/physics/body_svg > docs/model-postures.svg
add_executable(body_svg tools/body_svg.cpp)
target_link_libraries(body_svg PRIVATE halemu_emu_physics)
target_compile_options(body_svg PRIVATE ${HALEMU_WARNINGS})

# front view of the 3-D body: build/emulator/physics/body3d_svg > docs/model-3d-front.svg
add_executable(body3d_svg tools/body3d_svg.cpp)
target_link_libraries(body3d_svg PRIVATE halemu_emu_physics)
target_compile_options(body3d_svg PRIVATE ${HALEMU_WARNINGS})
