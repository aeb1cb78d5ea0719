// SPDX-License-Identifier: MIT
// URDF -> engine-neutral BodyModel (urdfdom), body kinematics and initial postures.
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "halemu/emu/body.hpp"
#include "urdf_loading.hpp"

namespace halemu::emu {

double BodyModel::TotalMass() const {
  double m = 0.0;
  for (const Link& link : links) m += link.mass_kg;
  return m;
}

int BodyModel::FindLink(std::string_view name) const {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

using urdfr::ToIsometry;

// True if the rotation is a pure rotation about y (keeps the model planar).
bool IsRotationAboutY(const Eigen::Matrix3d& r) {
  return std::fabs(r(1, 1) - 1.0) < 1e-9 && std::fabs(r(0, 1)) < 1e-9 &&
         std::fabs(r(2, 1)) < 1e-9 && std::fabs(r(1, 0)) < 1e-9 && std::fabs(r(1, 2)) < 1e-9;
}

struct Loader {
  const std::string& source;
  BodyModel model;
  std::vector<urdfr::Lump> lumps;
  std::map<std::string, int> joint_index_of_link;  // model link name -> joint index

  [[noreturn]] void Fail(const std::string& element, const std::string& what) const {
    urdfr::Fail(source, element, what);
  }

  // Adds a URDF link's inertial and colliders to model link `owner` with pose t_owner_link.
  void Absorb(const urdf::Link& link, int owner, const Eigen::Isometry3d& t_owner_link) {
    lumps[owner].Add(link, t_owner_link, source);
    for (const urdf::CollisionSharedPtr& col : link.collision_array) {
      int side = -1;
      const Collider c = urdfr::ReadCollider(link, *col, t_owner_link, source, &side);
      if (c.role == ContactRole::kPad) {
        const std::string where = "link '" + link.name + "' <collision name='" + col->name + "'>";
        const std::string foot = side == 0 ? "ankle_l" : "ankle_r";
        auto it = joint_index_of_link.find(model.links[owner].name);
        if (it == joint_index_of_link.end() || it->second != side * 3 + 2) {
          Fail(where, "a pad must be on the foot (the child link of joint " + foot + ")");
        }
        urdfr::RequireNewPad(model, c, where, source);
      }
      model.links[owner].colliders.push_back(c);
    }
  }
};

const char* const kJointNames[kNumJoints] = {"hip_l", "knee_l", "ankle_l",
                                             "hip_r", "knee_r", "ankle_r"};

}  // namespace

BodyModel LoadBodyModel(const std::string& urdf_text, const std::string& source_name) {
  // parse, capturing urdfdom's own messages (they name the element)
  const urdf::ModelInterfaceSharedPtr urdf_model = urdfr::Parse(urdf_text, source_name);
  Loader loader{source_name, {}, {}, {}};
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) loader.Fail("robot", "no root link");

  // the six actuated joints must exist, be revolute and form pelvis-thigh-shank-foot chains
  std::array<urdf::JointConstSharedPtr, kNumJoints> joints;
  for (int j = 0; j < kNumJoints; ++j) {
    joints[j] = urdf_model->getJoint(kJointNames[j]);
    if (!joints[j]) loader.Fail(std::string("joint '") + kJointNames[j] + "'", "missing");
    if (joints[j]->type != urdf::Joint::REVOLUTE) {
      loader.Fail(std::string("joint '") + kJointNames[j] + "'", "must be type=\"revolute\"");
    }
  }

  // model links: root first, then hip, knee, ankle children per side
  loader.model.links.resize(1 + kNumJoints);
  loader.lumps.resize(1 + kNumJoints);
  loader.model.links[0].name = root->name;
  loader.model.links[0].parent = -1;
  loader.model.links[0].revolute = false;
  std::map<std::string, int> owner_of_child;  // URDF child link of an actuated joint -> index
  for (int j = 0; j < kNumJoints; ++j) {
    Link& link = loader.model.links[1 + j];
    link.name = joints[j]->child_link_name;
    link.joint_name = joints[j]->name;
    link.joint_index = j;
    loader.joint_index_of_link[link.name] = j;
    owner_of_child[link.name] = 1 + j;
  }

  // walk the URDF tree: fixed joints lump into the owner, actuated joints start a model link
  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&)> walk =
      [&](const urdf::Link& link, int owner, const Eigen::Isometry3d& t_owner_link) {
        loader.Absorb(link, owner, t_owner_link);
        for (const urdf::JointSharedPtr& joint : link.child_joints) {
          const std::string where = "joint '" + joint->name + "'";
          const urdf::LinkConstSharedPtr child = urdf_model->getLink(joint->child_link_name);
          const Eigen::Isometry3d t_joint =
              t_owner_link * ToIsometry(joint->parent_to_joint_origin_transform);
          if (!IsRotationAboutY(t_joint.linear())) {
            loader.Fail(where, "origin rpy may only rotate about y (planar sagittal model)");
          }
          if (joint->type == urdf::Joint::FIXED) {
            walk(*child, owner, t_joint);
            continue;
          }
          auto it = owner_of_child.find(child->name);
          if (joint->type != urdf::Joint::REVOLUTE || it == owner_of_child.end()) {
            loader.Fail(where,
                        "only the six revolute joints hip/knee/ankle_<l|r> and fixed "
                        "joints are allowed");
          }
          const int index = it->second;
          const int j = index - 1;
          const int expected_parent = (j % 3 == 0) ? 0 : index - 1;
          if (owner != expected_parent) {
            loader.Fail(where, "must attach to " + loader.model.links[expected_parent].name +
                                   " (pelvis -> hip -> knee -> ankle chain)");
          }
          Link& ml = loader.model.links[index];
          ml.parent = owner;
          ml.joint_origin = t_joint;
          ml.revolute = true;
          const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (axis.norm() < 1e-9 ||
              axis.normalized().cross(Eigen::Vector3d::UnitY()).norm() > 1e-9) {
            loader.Fail(where, "<axis> must be along +y or -y (planar sagittal model)");
          }
          ml.axis = axis.normalized();
          if (!joint->limits) loader.Fail(where, "missing <limit>");
          ml.lower_rad = joint->limits->lower;
          ml.upper_rad = joint->limits->upper;
          if (!(ml.lower_rad < ml.upper_rad)) loader.Fail(where, "<limit> lower must be < upper");
          walk(*child, index, Eigen::Isometry3d::Identity());
        }
      };
  walk(*root, 0, Eigen::Isometry3d::Identity());

  // finish the lumps: total mass, CoM, inertia about the CoM (parallel-axis theorem)
  for (size_t i = 0; i < loader.model.links.size(); ++i) {
    Link& link = loader.model.links[i];
    if (i > 0 && link.parent < 0) {
      loader.Fail("link '" + link.name + "'", "not reachable from the root link");
    }
    loader.lumps[i].Finish(&link, source_name);
    if (!(link.inertia_kgm2(1, 1) > 0.0)) {
      loader.Fail("link '" + link.name + "'", "no inertia about y");
    }
  }

  // every FRF pad must be present
  urdfr::RequireAllPads(loader.model, source_name);
  return loader.model;
}

BodyModel LoadBodyModelFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the URDF file");
  std::ostringstream text;
  text << in.rdbuf();
  return LoadBodyModel(text.str(), path);
}

std::vector<Eigen::Isometry3d> ForwardKinematics(const BodyModel& model, const BodyState& state) {
  std::vector<Eigen::Isometry3d> poses(model.links.size(), Eigen::Isometry3d::Identity());
  for (size_t i = 0; i < model.links.size(); ++i) {
    const Link& link = model.links[i];
    if (link.parent < 0) {
      // planar root: translate in x-z, pitch about +y
      poses[i] = Eigen::Translation3d(state.root_x_m, 0.0, state.root_z_m) *
                 Eigen::AngleAxisd(state.root_pitch_rad, Eigen::Vector3d::UnitY());
      continue;
    }
    const double q = link.joint_index >= 0 ? state.q_rad[link.joint_index] : 0.0;
    poses[i] = poses[link.parent] * link.joint_origin * Eigen::AngleAxisd(q, link.axis);
  }
  return poses;
}

Eigen::Vector3d KinematicCenterOfMass(const BodyModel& model, const BodyState& state) {
  const std::vector<Eigen::Isometry3d> poses = ForwardKinematics(model, state);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < model.links.size(); ++i) {
    sum += model.links[i].mass_kg * (poses[i] * model.links[i].com_m);
  }
  return sum / model.TotalMass();
}

namespace {

// Lowest world z over the colliders of one role (sphere bottom / box bottom face).
double LowestPoint(const BodyModel& model, const std::vector<Eigen::Isometry3d>& poses,
                   ContactRole role, double* x_at_lowest = nullptr) {
  double lowest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < model.links.size(); ++i) {
    for (const Collider& c : model.links[i].colliders) {
      if (c.role != role) continue;
      const Eigen::Vector3d p = poses[i] * c.position_m;
      double bottom = p.z() - c.radius_m;
      if (c.shape == Collider::Shape::kBox) {
        // support of the rotated box along -z
        bottom = p.z() - poses[i].linear().row(2).cwiseAbs().dot(c.half_extents_m.transpose());
      }
      if (bottom < lowest) {
        lowest = bottom;
        if (x_at_lowest) *x_at_lowest = p.x();
      }
    }
  }
  return lowest;
}

// Clearance of the seat colliders from the seat in the sagittal plane: the smallest signed
// distance (negative: penetration) of any kSeat collider from the seat taken as solid from
// its top down (a body below the seat top and over it is inside it), so a thigh sphere overhanging the front edge counts by its distance to the edge,
// not as if the seat went on under it. *over_seat: whether some seat collider's centre lies
// over the seat top (the body rests on the seat, not on its edge alone); *x_touch: the x of
// the closest collider's centre.
double SeatClearance(const BodyModel& model, const std::vector<Eigen::Isometry3d>& poses,
                     const Environment& env, bool* over_seat, double* x_touch) {
  const double x_lo = env.seat_center_m.x() - env.seat_half_extents_m.x();
  const double x_hi = env.seat_center_m.x() + env.seat_half_extents_m.x();
  const double z_hi = env.seat_center_m.z() + env.seat_half_extents_m.z();
  double best = std::numeric_limits<double>::infinity();
  bool over = false;
  for (size_t i = 0; i < model.links.size(); ++i) {
    for (const Collider& c : model.links[i].colliders) {
      if (c.role != ContactRole::kSeat) continue;
      const Eigen::Vector3d p = poses[i] * c.position_m;
      double radius = c.radius_m;
      if (c.shape == Collider::Shape::kBox) {
        radius = poses[i].linear().row(2).cwiseAbs().dot(c.half_extents_m.transpose());
      }
      // signed distance of a point from the region [x_lo, x_hi] x (-inf, z_hi]
      const double dx = std::max(x_lo - p.x(), p.x() - x_hi);
      const double dz = p.z() - z_hi;
      const double outside = std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
      const double d = (dx > 0.0 || dz > 0.0 ? outside : std::max(dx, dz)) - radius;
      if (p.x() >= x_lo && p.x() <= x_hi) over = true;
      if (d < best) {
        best = d;
        if (x_touch) *x_touch = p.x();
      }
    }
  }
  if (over_seat) *over_seat = over;
  return best;
}

}  // namespace

BodyState FeetFlatState(const BodyModel& model, const Environment& env,
                        const std::array<double, 3>& leg_q_rad, double ankle_x_m) {
  BodyState state;
  for (int side = 0; side < 2; ++side) {
    for (int j = 0; j < 3; ++j) state.q_rad[side * 3 + j] = leg_q_rad[j];
  }
  // level the left foot: its world pitch with the root at pitch 0, then undo it
  const int foot = [&] {
    for (size_t i = 0; i < model.links.size(); ++i) {
      if (model.links[i].joint_index == 2) return static_cast<int>(i);
    }
    throw std::invalid_argument("FeetFlatState: the model has no ankle_l");
  }();
  std::vector<Eigen::Isometry3d> poses = ForwardKinematics(model, state);
  const Eigen::Matrix3d r = poses[foot].linear();
  state.root_pitch_rad = -std::atan2(r(0, 2), r(0, 0));
  // put the lowest pad on the floor and the ankle axis at ankle_x_m
  poses = ForwardKinematics(model, state);
  state.root_z_m = env.floor_z_m - LowestPoint(model, poses, ContactRole::kPad);
  state.root_x_m = ankle_x_m - poses[foot].translation().x();
  return state;
}

BodyState StandingState(const BodyModel& model, const Environment& env, double ankle_x_m) {
  return FeetFlatState(model, env, {0.0, 0.0, 0.0}, ankle_x_m);
}

namespace {

BodyState SeatedStateAt(const BodyModel& model, const Environment& env, double knee_rad,
                        double trunk_pitch_rad, double ankle_x_m) {
  const double seat_top = env.seat_center_m.z() + env.seat_half_extents_m.z();
  // gap between the lowest seat sphere and the seat top for an ankle angle
  auto state_for = [&](double ankle) {
    return FeetFlatState(model, env, {knee_rad - ankle + trunk_pitch_rad, knee_rad, ankle},
                         ankle_x_m);
  };
  // clearance between the seat colliders and the seat block for an ankle angle
  auto gap = [&](double ankle, bool* over = nullptr, double* x = nullptr) {
    const BodyState s = state_for(ankle);
    return SeatClearance(model, ForwardKinematics(model, s), env, over, x);
  };
  // scan up from plantarflexion for the first angle that lifts the seat colliders clear of
  // the seat (the hip rises with dorsiflexion until the thigh tilts down too far), bisect
  const double step = 1.0 * kPi / 180.0;
  double lo = -30.0 * kPi / 180.0;
  if (!(gap(lo) < 0.0)) {
    throw std::invalid_argument(
        "SeatedState: the seat (top " + std::to_string(seat_top) +
        " m) is too low for this body at knee_rad = " + std::to_string(knee_rad));
  }
  double hi = lo;
  while (gap(hi) < 0.0) {
    lo = hi;
    hi += step;
    if (hi > 45.0 * kPi / 180.0) {
      throw std::invalid_argument(
          "SeatedState: no ankle angle in [-30, 45] deg puts the seat colliders on the seat "
          "(top " +
          std::to_string(seat_top) + " m); check the chair height and knee_rad");
    }
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gap(mid) < 0.0 ? lo : hi) = mid;
  }
  // he must sit on the seat, not balance on its front edge with his thighs
  bool over_seat = false;
  double x_contact = 0.0;
  gap(hi, &over_seat, &x_contact);
  const double seat_min_x = env.seat_center_m.x() - env.seat_half_extents_m.x();
  const double seat_max_x = env.seat_center_m.x() + env.seat_half_extents_m.x();
  if (!over_seat) {
    throw std::invalid_argument(
        "SeatedState: no seat collider is over the seat [" + std::to_string(seat_min_x) + ", " +
        std::to_string(seat_max_x) + "] m (closest at x = " + std::to_string(x_contact) +
        " m); change ankle_x_m or the chair's front edge");
  }
  return state_for(hi);
}

}  // namespace

bool InSeatedRange(const BodyState& state, const SeatedRange& range) {
  for (int j = 0; j < 3; ++j) {
    if (state.q_rad[j] < range.min_rad[j] - 1e-9 || state.q_rad[j] > range.max_rad[j] + 1e-9) {
      return false;
    }
  }
  return true;
}

BodyState SeatedState(const BodyModel& model, const Environment& env, double knee_rad,
                      double trunk_pitch_rad, double ankle_x_m, const SeatedRange& range) {
  if (!env.chair_present) {
    throw std::invalid_argument("SeatedState: the environment has no chair (chair_present)");
  }
  // the knee angle asked for, else the nearest one (1 deg steps, inside range) that seats him
  // on this chair with his feet where they are and every joint inside the seated range: a
  // taller chair or a seat further back changes how his thighs and shanks must lie, as it
  // does when a therapist seats him (a higher chair: knees less bent, not the shank tipped
  // forward past the ankle's range)
  std::string first_error;
  auto attempt = [&](double q, BodyState* out) {
    try {
      const BodyState s = SeatedStateAt(model, env, q, trunk_pitch_rad, ankle_x_m);
      if (InSeatedRange(s, range)) {
        *out = s;
        return true;
      }
      if (first_error.empty()) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "SeatedState: at knee %.1f deg the seat puts hip %.1f / ankle %.1f deg "
                      "outside the seated range (hip %.0f..%.0f, ankle %.0f..%.0f deg)",
                      q * 180.0 / kPi, s.q_rad[0] * 180.0 / kPi, s.q_rad[2] * 180.0 / kPi,
                      range.min_rad[0] * 180.0 / kPi, range.max_rad[0] * 180.0 / kPi,
                      range.min_rad[2] * 180.0 / kPi, range.max_rad[2] * 180.0 / kPi);
        first_error = buf;
      }
    } catch (const std::invalid_argument& e) {
      if (first_error.empty()) first_error = e.what();
    }
    return false;
  };
  BodyState state;
  if (attempt(knee_rad, &state)) return state;
  const double step = kPi / 180.0;
  for (int k = 1; k <= 90; ++k) {
    for (const double sign : {1.0, -1.0}) {
      const double q = knee_rad + sign * k * step;
      if (q < range.min_rad[1] || q > range.max_rad[1]) continue;
      if (attempt(q, &state)) return state;
    }
  }
  throw std::invalid_argument(first_error + "; no knee angle in " +
                              std::to_string(static_cast<int>(std::lround(range.min_rad[1] * 180.0 / kPi))) +
                              ".." +
                              std::to_string(static_cast<int>(std::lround(range.max_rad[1] * 180.0 / kPi))) +
                              " deg seats him inside it: change the chair height, the seat or the feet");
}

}  // namespace halemu::emu
