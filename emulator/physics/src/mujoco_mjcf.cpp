// SPDX-License-Identifier: MIT
// BodyModel + Environment -> MJCF text for MuJoCo 2.2.2 (see mujoco_mjcf.hpp).
#include "mujoco_mjcf.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <sstream>
#include <string>

namespace halemu::emu::mjcf {
namespace {

// Contacts a pair can produce at most (box-box: 8) and constraint rows per contact (elliptic
// cone, condim 3: normal + two tangents): the size of MuJoCo's contact and efc buffers.
constexpr int kMaxContactsPerPair = 8;
constexpr int kRowsPerContact = 3;
// Ratio of the frictional to the normal impedance (elliptic cones): the tangential
// regularisation is the normal one / impratio, so a sticking contact creeps at
// CFM / impratio per newton of friction (docs/engines.md, "MuJoCo backend").
constexpr double kImpRatio = 1000.0;
// Newton solver: converges to the tolerance in a few iterations on this 9-dof model.
constexpr int kSolverIterations = 100;
constexpr double kSolverTolerance = 1e-12;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

// MuJoCo quaternions are w x y z.
std::string Quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return Num(q.w()) + " " + Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z());
}

}  // namespace

std::string BodyName(int link) { return "link" + std::to_string(link); }

std::string GeomName(int link, int collider) {
  return BodyName(link) + "_c" + std::to_string(collider);
}

std::string BuildMjcf(const BodyModel& body, const Environment& env, const BackendOptions& opt) {
  std::ostringstream x;
  const int n_links = static_cast<int>(body.links.size());
  // pairs: every body geom with the floor and the chair (a pinned root's geoms with nothing)
  int n_pairs = 0;
  for (int i = 0; i < n_links; ++i) {
    if (opt.fixed_root && i == 0) continue;
    n_pairs += static_cast<int>(body.links[i].colliders.size()) * (env.chair_present ? 2 : 1);
  }
  if (!opt.contacts) n_pairs = 0;
  const int ncon = std::max(1, n_pairs * kMaxContactsPerPair);

  x << "<mujoco model=\"halemu-body\">\n";
  // radians; inertials are given, never computed from geoms
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>\n";
  x << "  <size nconmax=\"" << ncon << "\" njmax=\"" << ncon * kRowsPerContact << "\"/>\n";
  x << "  <option timestep=\"" << Num(opt.h_s) << "\" gravity=\"0 0 " << Num(-env.gravity_mps2)
    << "\" integrator=\"Euler\" solver=\"Newton\" iterations=\"" << kSolverIterations
    << "\" tolerance=\"" << Num(kSolverTolerance) << "\" cone=\"elliptic\" impratio=\""
    << Num(kImpRatio) << "\" jacobian=\"dense\" collision=\"predefined\">\n";
  // no joint limits, no frictionloss, no actuators: only the contacts are constraints
  x << "    <flag limit=\"disable\" frictionloss=\"disable\" equality=\"disable\""
    << (opt.contacts ? "" : " contact=\"disable\"") << "/>\n";
  x << "  </option>\n";
  x << "  <worldbody>\n";
  if (opt.contacts) {
    x << "    <geom name=\"" << kFloorGeom << "\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 "
      << Num(env.floor_z_m) << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    if (env.chair_present) {
      x << "    <geom name=\"" << kChairGeom << "\" type=\"box\" size=\""
        << Vec(env.seat_half_extents_m) << "\" pos=\"" << Vec(env.seat_center_m)
        << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    }
  }
  // the tree: bodies nest, so write each link's subtree recursively
  std::function<void(int, int)> write = [&](int i, int depth) {
    const Link& l = body.links[i];
    const std::string pad(2 * depth, ' ');
    if (i == 0) {
      x << pad << "<body name=\"" << BodyName(0) << "\" pos=\"0 0 0\""
        << (opt.fixed_root ? " mocap=\"true\"" : "") << ">\n";
      if (!opt.fixed_root && opt.root == RootJoint::kFloating) {
        x << pad << "  <freejoint name=\"root\"/>\n";
      } else if (!opt.fixed_root) {
        x << pad << "  <joint name=\"root_x\" type=\"slide\" axis=\"1 0 0\" pos=\"0 0 0\"/>\n";
        x << pad << "  <joint name=\"root_z\" type=\"slide\" axis=\"0 0 1\" pos=\"0 0 0\"/>\n";
        x << pad << "  <joint name=\"root_pitch\" type=\"hinge\" axis=\"0 1 0\" pos=\"0 0 0\"/>\n";
      }
    } else {
      x << pad << "<body name=\"" << BodyName(i) << "\" pos=\"" << Vec(l.joint_origin.translation())
        << "\" quat=\"" << Quat(l.joint_origin.linear()) << "\">\n";
      x << pad << "  <joint name=\"" << l.name << "\" type=\"hinge\" axis=\"" << Vec(l.axis)
        << "\" pos=\"0 0 0\"/>\n";
    }
    const Eigen::Matrix3d& in = l.inertia_kgm2;
    x << pad << "  <inertial pos=\"" << Vec(l.com_m) << "\" mass=\"" << Num(l.mass_kg)
      << "\" fullinertia=\"" << Num(in(0, 0)) << " " << Num(in(1, 1)) << " " << Num(in(2, 2))
      << " " << Num(in(0, 1)) << " " << Num(in(0, 2)) << " " << Num(in(1, 2)) << "\"/>\n";
    if (opt.contacts) {
      for (size_t c = 0; c < l.colliders.size(); ++c) {
        const Collider& col = l.colliders[c];
        x << pad << "  <geom name=\"" << GeomName(i, static_cast<int>(c)) << "\" pos=\""
          << Vec(col.position_m) << "\" contype=\"0\" conaffinity=\"0\" ";
        if (col.shape == Collider::Shape::kSphere) {
          x << "type=\"sphere\" size=\"" << Num(col.radius_m) << "\"/>\n";
        } else {
          x << "type=\"box\" size=\"" << Vec(col.half_extents_m) << "\"/>\n";
        }
      }
    }
    for (int k = i + 1; k < n_links; ++k) {
      if (body.links[k].parent == i) write(k, depth + 1);
    }
    x << pad << "</body>\n";
  };
  write(0, 2);
  x << "  </worldbody>\n";
  if (n_pairs > 0) {
    x << "  <contact>\n";
    for (int i = 0; i < n_links; ++i) {
      if (opt.fixed_root && i == 0) continue;
      for (size_t c = 0; c < body.links[i].colliders.size(); ++c) {
        const std::string g = GeomName(i, static_cast<int>(c));
        x << "    <pair geom1=\"" << g << "\" geom2=\"" << kFloorGeom
          << "\" condim=\"3\" margin=\"0\" gap=\"0\" friction=\"" << Num(env.foot_floor.friction)
          << " " << Num(env.foot_floor.friction) << " 0 0 0\"/>\n";
        if (env.chair_present) {
          x << "    <pair geom1=\"" << g << "\" geom2=\"" << kChairGeom
            << "\" condim=\"3\" margin=\"0\" gap=\"0\" friction=\""
            << Num(env.body_chair.friction) << " " << Num(env.body_chair.friction)
            << " 0 0 0\"/>\n";
        }
      }
    }
    x << "  </contact>\n";
  }
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace halemu::emu::mjcf
