// SPDX-License-Identifier: MIT
// The URDF loaders' shared parts (planar body_model.cpp, 3-D body3d_model.cpp).
#include "urdf_loading.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <stdexcept>

namespace halemu::emu::urdfr {

namespace {

// Collects urdfdom's console_bridge messages during one parse so the error names the element;
// installed for its lifetime.
class ScopedCapture : public console_bridge::OutputHandler {
 public:
  ScopedCapture() { console_bridge::useOutputHandler(this); }
  ~ScopedCapture() override { console_bridge::restorePreviousOutputHandler(); }
  ScopedCapture(const ScopedCapture&) = delete;
  ScopedCapture& operator=(const ScopedCapture&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      text_ += (text_.empty() ? "" : "; ") + text;
    }
  }
  const std::string& Text() const { return text_; }

 private:
  std::string text_;
};

const char* const kPadNames[3] = {"toe", "ball", "heel"};

}  // namespace

void Fail(const std::string& source, const std::string& element, const std::string& what) {
  throw std::runtime_error(source + ": " + element + ": " + what);
}

urdf::ModelInterfaceSharedPtr Parse(const std::string& text, const std::string& source) {
  ScopedCapture capture;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    throw std::runtime_error(source + ": URDF parse error: " + e.what());
  }
  if (!model) {
    throw std::runtime_error(source + ": URDF parse error: " +
                             (capture.Text().empty() ? "malformed XML" : capture.Text()));
  }
  return model;
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

void Lump::Add(const urdf::Link& link, const Eigen::Isometry3d& t_owner_link,
               const std::string& source) {
  if (!link.inertial) return;
  const std::string where = "link '" + link.name + "'";
  const urdf::Inertial& in = *link.inertial;
  if (!(in.mass > 0.0) || !std::isfinite(in.mass)) {
    Fail(source, where,
         "<inertial><mass value> must be a number > 0, got " + std::to_string(in.mass));
  }
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (in.ixx < 0 || in.iyy < 0 || in.izz < 0 || !inertia.allFinite()) {
    Fail(source, where, "<inertial><inertia> diagonal must be finite and >= 0");
  }
  const Eigen::Isometry3d t = t_owner_link * ToIsometry(in.origin);
  parts_.emplace_back(in.mass, t.translation(), t.linear() * inertia * t.linear().transpose());
}

void Lump::Finish(Link* link, const std::string& source) const {
  double m = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (const auto& [pm, c, own] : parts_) {
    m += pm;
    first_moment += pm * c;
  }
  if (!(m > 0.0)) Fail(source, "link '" + link->name + "'", "no mass (missing <inertial>)");
  link->mass_kg = m;
  link->com_m = first_moment / m;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& [pm, c, own] : parts_) {
    const Eigen::Vector3d d = c - link->com_m;
    inertia += own + pm * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  link->inertia_kgm2 = inertia;
}

Collider ReadCollider(const urdf::Link& link, const urdf::Collision& col,
                      const Eigen::Isometry3d& t_owner_link, const std::string& source,
                      int* pad_side) {
  const std::string where = "link '" + link.name + "' <collision name='" + col.name + "'>";
  if (!col.geometry) Fail(source, where, "missing <geometry>");
  const Eigen::Isometry3d t = t_owner_link * ToIsometry(col.origin);
  Collider c;
  c.position_m = t.translation();
  if (col.geometry->type == urdf::Geometry::SPHERE) {
    c.shape = Collider::Shape::kSphere;
    c.radius_m = static_cast<const urdf::Sphere&>(*col.geometry).radius;
    if (!(c.radius_m > 0.0)) Fail(source, where, "sphere radius must be > 0");
  } else if (col.geometry->type == urdf::Geometry::BOX) {
    c.shape = Collider::Shape::kBox;
    const urdf::Vector3& dim = static_cast<const urdf::Box&>(*col.geometry).dim;
    c.half_extents_m = 0.5 * Eigen::Vector3d(dim.x, dim.y, dim.z);
    if (!(c.half_extents_m.minCoeff() > 0.0)) Fail(source, where, "box size must be > 0");
    if (!t.linear().isIdentity(1e-9)) {
      Fail(source, where, "a box must be axis-aligned with its segment (no rotation)");
    }
  } else {
    Fail(source, where, "only <sphere> and <box> collision geometry is supported");
  }
  *pad_side = -1;
  c.role = ContactRole::kOther;
  if (col.name.rfind("pad_", 0) == 0) {
    int pad = -1;
    for (int i = 0; i < 3; ++i) {
      for (int s = 0; s < 2; ++s) {
        if (col.name == std::string("pad_") + kPadNames[i] + (s == 0 ? "_l" : "_r")) {
          pad = i;
          *pad_side = s;
        }
      }
    }
    if (pad < 0) Fail(source, where, "a pad name must be pad_<toe|ball|heel>_<l|r>");
    if (c.shape != Collider::Shape::kSphere) Fail(source, where, "a pad must be a sphere");
    c.role = ContactRole::kPad;
    c.pad_index = *pad_side * 3 + pad;
  } else if (col.name.rfind("seat_", 0) == 0) {
    c.role = ContactRole::kSeat;
  }
  return c;
}

void RequireNewPad(const BodyModel& model, const Collider& c, const std::string& where,
                   const std::string& source) {
  for (const Link& l : model.links) {
    for (const Collider& other : l.colliders) {
      if (other.pad_index == c.pad_index) Fail(source, where, "duplicate pad");
    }
  }
}

void RequireAllPads(const BodyModel& model, const std::string& source) {
  for (int pad = 0; pad < kNumPads; ++pad) {
    bool found = false;
    for (const Link& l : model.links) {
      for (const Collider& c : l.colliders) found = found || c.pad_index == pad;
    }
    if (!found) {
      Fail(source,
           std::string("collision 'pad_") + kPadNames[pad % 3] + (pad < 3 ? "_l" : "_r") + "'",
           "missing (all six FRF pads are required)");
    }
  }
}

}  // namespace halemu::emu::urdfr
