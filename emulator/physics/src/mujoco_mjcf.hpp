// SPDX-License-Identifier: MIT
#pragma once

#include <string>

#include "halemu/emu/physics_backend.hpp"

/// The MJCF text of the body for MuJoCo 2.2.2 (internal to emulator/physics). MuJoCo 2.2 has
/// no model-editing API (mjSpec came in 3.2), so the MuJoCo backend writes the same
/// BodyModel as MJCF and compiles it through mj_loadXML from a virtual file (docs/engines.md,
/// "MuJoCo backend").
namespace halemu::emu::mjcf {

/// Name of the MuJoCo body of model link i ("link<i>").
std::string BodyName(int link);
/// Name of the geom of collider c of model link i ("link<i>_c<c>").
std::string GeomName(int link, int collider);
/// Names of the environment geoms.
inline constexpr const char* kFloorGeom = "floor";
inline constexpr const char* kChairGeom = "chair";

/// The whole model: options (fixed step h, gravity along -z, semi-implicit Euler, Newton
/// solver, elliptic friction cone, predefined pairs only), the floor plane and the chair box,
/// and the body tree: link 0 with the planar root (slide x, slide z, hinge y, in that order:
/// pose = T(x, 0, z) R_y(pitch), as ForwardKinematics), with RootJoint::kFloating a free
/// joint (6 DOF), or, with opt.fixed_root, as a mocap
/// body (a pose that SetState moves and nothing else can); every other link a child body at
/// its joint origin with one undamped, unlimited hinge about its flexion axis; the inertial
/// of every link (mass, CoM, full tensor in link axes); one geom per collider (the pads are
/// separate geoms, so each pad's force is its own). Geoms take part in no default collision
/// (contype = conaffinity = 0): each body geom has one explicit <pair> with the floor and,
/// when the chair is present, one with the chair, carrying that surface's friction. The
/// pairs' solref/solimp are placeholders, set after compilation from the contact law
/// (MujocoContactLaw in mujoco_backend.cpp). Numbers printed with 17 significant digits.
std::string BuildMjcf(const BodyModel& body, const Environment& env, const BackendOptions& opt);

}  // namespace halemu::emu::mjcf
