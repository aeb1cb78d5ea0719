// SPDX-License-Identifier: MIT
#pragma once

#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <Eigen/Geometry>
#include <string>
#include <tuple>
#include <vector>

#include "halemu/emu/physics_backend.hpp"

/// What the planar and the 3-D URDF loaders share (internal to emulator/physics): parsing
/// with urdfdom's messages captured, poses, lumping fixed children's mass into a model link,
/// and reading a <collision> into a Collider with its role from its name. Every error is a
/// std::runtime_error "<source>: <element>: <what>".
namespace halemu::emu::urdfr {

/// Throws "<source>: <element>: <what>".
[[noreturn]] void Fail(const std::string& source, const std::string& element,
                       const std::string& what);

/// Parses URDF text; urdfdom's console messages are captured (not printed) and make the
/// error's text. Not thread-safe (urdfdom's process-wide console_bridge handler).
urdf::ModelInterfaceSharedPtr Parse(const std::string& text, const std::string& source);

/// A urdfdom pose as an isometry.
Eigen::Isometry3d ToIsometry(const urdf::Pose& pose);

/// The URDF links' inertials lumped into one model link.
class Lump {
 public:
  /// Adds link's <inertial> (if any) at pose t_owner_link in the model link's frame; checks
  /// mass > 0 and a finite inertia with a non-negative diagonal.
  void Add(const urdf::Link& link, const Eigen::Isometry3d& t_owner_link,
           const std::string& source);
  /// Sets the model link's mass, CoM and inertia about the CoM (parallel-axis theorem);
  /// fails "no mass (missing <inertial>)" when nothing was added.
  void Finish(Link* link, const std::string& source) const;

 private:
  // each part: mass, CoM, inertia about its own CoM, in the model link frame
  std::vector<std::tuple<double, Eigen::Vector3d, Eigen::Matrix3d>> parts_;
};

/// One <collision> of `link` as a Collider in the owner's frame (pose t_owner_link): a sphere
/// or an axis-aligned box; its role from the name, "pad_<toe|ball|heel>_<l|r>" (a sphere) ->
/// kPad with pad_index (*pad_side = 0 left, 1 right), "seat_*" -> kSeat, else kOther
/// (*pad_side = -1 for both).
Collider ReadCollider(const urdf::Link& link, const urdf::Collision& col,
                      const Eigen::Isometry3d& t_owner_link, const std::string& source,
                      int* pad_side);

/// Fails "duplicate pad" if a collider of the model already has c's pad index.
void RequireNewPad(const BodyModel& model, const Collider& c, const std::string& where,
                   const std::string& source);

/// Fails naming the first of the six FRF pads the model lacks.
void RequireAllPads(const BodyModel& model, const std::string& source);

}  // namespace halemu::emu::urdfr
