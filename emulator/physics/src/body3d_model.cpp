// SPDX-License-Identifier: MIT
// The 3-D body's URDF -> BodyModel (urdfdom for the tree, tinyxml2 for halemu's passive-joint
// element), the passive joint law, and its kinematics (issue 18, first slice).
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "halemu/emu/body3d.hpp"
#include "urdf_loading.hpp"

namespace halemu::emu {

std::vector<int> BodyModel::PassiveLinks() const {
  std::vector<int> out;
  for (size_t i = 1; i < links.size(); ++i) {
    if (links[i].revolute && links[i].joint_index < 0) out.push_back(static_cast<int>(i));
  }
  return out;
}

double PassiveJointMoment(const Link& link, double q, double qd) {
  const PassiveJointLaw& p = link.passive;
  double m = -p.stiffness_Nm_per_rad * (q - p.rest_rad) - p.damping_Nms_per_rad * qd;
  // one-sided end stops: a spring-damper that only pushes back into the range
  if (p.stop_stiffness_Nm_per_rad > 0.0) {
    if (q > link.upper_rad) {
      m += std::min(0.0, -p.stop_stiffness_Nm_per_rad * (q - link.upper_rad) -
                             p.stop_damping_Nms_per_rad * qd);
    } else if (q < link.lower_rad) {
      m += std::max(0.0, -p.stop_stiffness_Nm_per_rad * (q - link.lower_rad) -
                             p.stop_damping_Nms_per_rad * qd);
    }
  }
  return m;
}

namespace {

using urdfr::ToIsometry;

const char* const kActuated[kNumJoints] = {"hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r"};

struct Loader3d {
  const std::string& source;
  BodyModel model;
  std::vector<urdfr::Lump> lumps;               // per model link
  std::map<std::string, PassiveJointLaw> laws;  // from <halemu_passive>, by joint name
  std::map<int, int> foot_side;                 // model link -> side, for the subtalar children

  [[noreturn]] void Fail(const std::string& element, const std::string& what) const {
    urdfr::Fail(source, element, what);
  }

  void Absorb(const urdf::Link& link, int owner, const Eigen::Isometry3d& t) {
    lumps[owner].Add(link, t, source);
    for (const urdf::CollisionSharedPtr& col : link.collision_array) {
      int side = -1;
      const Collider c = urdfr::ReadCollider(link, *col, t, source, &side);
      if (c.role == ContactRole::kPad) {
        const std::string where = "link '" + link.name + "' <collision name='" + col->name + "'>";
        auto it = foot_side.find(owner);
        if (it == foot_side.end() || it->second != side) {
          Fail(where, std::string("a pad must be on the child link of joint subtalar") +
                          (side == 0 ? "_l" : "_r"));
        }
        urdfr::RequireNewPad(model, c, where, source);
      }
      model.links[owner].colliders.push_back(c);
    }
  }
};

// Reads every <joint><halemu_passive .../></joint> of the document.
std::map<std::string, PassiveJointLaw> ReadPassiveLaws(const std::string& text,
                                                       const std::string& source) {
  std::map<std::string, PassiveJointLaw> out;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(source + ": URDF parse error: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw std::runtime_error(source + ": no <robot> element");
  for (const tinyxml2::XMLElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const tinyxml2::XMLElement* p = j->FirstChildElement("halemu_passive");
    if (p == nullptr) continue;
    const char* name = j->Attribute("name");
    const std::string where = std::string(source) + ": joint '" + (name ? name : "?") + "' (line " +
                              std::to_string(p->GetLineNum()) + ") <halemu_passive>: ";
    PassiveJointLaw law;
    const struct {
      const char* attr;
      double* field;
      bool signed_ok;
    } kAttrs[] = {{"stiffness", &law.stiffness_Nm_per_rad, false},
                  {"rest", &law.rest_rad, true},
                  {"stop_stiffness", &law.stop_stiffness_Nm_per_rad, false},
                  {"stop_damping", &law.stop_damping_Nms_per_rad, false}};
    for (const auto& a : kAttrs) {
      if (p->QueryDoubleAttribute(a.attr, a.field) != tinyxml2::XML_SUCCESS) {
        throw std::runtime_error(where + a.attr + " must be a number");
      }
      if (!std::isfinite(*a.field) || (!a.signed_ok && *a.field < 0.0)) {
        throw std::runtime_error(where + a.attr + " must be finite" +
                                 (a.signed_ok ? "" : " and >= 0"));
      }
    }
    out[name ? name : ""] = law;
  }
  return out;
}

}  // namespace

BodyModel LoadBody3dModel(const std::string& urdf_text, const std::string& source_name) {
  const urdf::ModelInterfaceSharedPtr urdf_model = urdfr::Parse(urdf_text, source_name);
  Loader3d loader{source_name, {}, {}, ReadPassiveLaws(urdf_text, source_name), {}};
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) loader.Fail("robot", "no root link");
  Link root_link;
  root_link.name = root->name;
  root_link.revolute = false;
  loader.model.links.push_back(root_link);
  loader.lumps.emplace_back();

  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&)> walk =
      [&](const urdf::Link& link, int owner, const Eigen::Isometry3d& t) {
        loader.Absorb(link, owner, t);
        for (const urdf::JointSharedPtr& joint : link.child_joints) {
          const std::string where = "joint '" + joint->name + "'";
          const urdf::LinkConstSharedPtr child = urdf_model->getLink(joint->child_link_name);
          const Eigen::Isometry3d t_joint = t * ToIsometry(joint->parent_to_joint_origin_transform);
          if (joint->type == urdf::Joint::FIXED) {
            walk(*child, owner, t_joint);
            continue;
          }
          if (joint->type != urdf::Joint::REVOLUTE) {
            loader.Fail(where, "only revolute and fixed joints are allowed");
          }
          Link ml;
          ml.name = child->name;
          ml.joint_name = joint->name;
          ml.parent = owner;
          ml.joint_origin = t_joint;
          const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (!(axis.norm() > 1e-9)) loader.Fail(where, "<axis> must not be zero");
          ml.axis = axis.normalized();
          if (!joint->limits) loader.Fail(where, "missing <limit>");
          ml.lower_rad = joint->limits->lower;
          ml.upper_rad = joint->limits->upper;
          if (!(ml.lower_rad <= ml.upper_rad)) loader.Fail(where, "<limit> lower must be <= upper");
          for (int j = 0; j < kNumJoints; ++j) {
            if (joint->name == kActuated[j]) ml.joint_index = j;
          }
          if (ml.joint_index < 0) {
            auto it = loader.laws.find(joint->name);
            if (it == loader.laws.end()) {
              loader.Fail(where, "a passive joint needs its <halemu_passive> law");
            }
            ml.passive = it->second;
            ml.passive.damping_Nms_per_rad = joint->dynamics ? joint->dynamics->damping : 0.0;
            if (!(ml.passive.damping_Nms_per_rad >= 0.0)) {
              loader.Fail(where, "<dynamics damping> must be >= 0");
            }
          }
          const int index = static_cast<int>(loader.model.links.size());
          for (int s = 0; s < 2; ++s) {
            if (joint->name == std::string("subtalar") + (s == 0 ? "_l" : "_r")) {
              loader.foot_side[index] = s;
            }
          }
          loader.model.links.push_back(ml);
          loader.lumps.emplace_back();
          walk(*child, index, Eigen::Isometry3d::Identity());
        }
      };
  walk(*root, 0, Eigen::Isometry3d::Identity());

  for (int j = 0; j < kNumJoints; ++j) {
    bool found = false;
    for (const Link& l : loader.model.links) found = found || l.joint_index == j;
    if (!found) loader.Fail(std::string("joint '") + kActuated[j] + "'", "missing");
  }
  for (size_t i = 0; i < loader.model.links.size(); ++i) {
    loader.lumps[i].Finish(&loader.model.links[i], source_name);
  }
  urdfr::RequireAllPads(loader.model, source_name);
  return loader.model;
}

std::vector<Eigen::Isometry3d> FloatingKinematics(const BodyModel& model, const FloatingState& s) {
  std::vector<Eigen::Isometry3d> poses(model.links.size(), Eigen::Isometry3d::Identity());
  size_t k = 0;
  for (size_t i = 0; i < model.links.size(); ++i) {
    const Link& link = model.links[i];
    if (link.parent < 0) {
      poses[i].linear() = s.root_orientation.normalized().toRotationMatrix();
      poses[i].translation() = s.root_position_m;
      continue;
    }
    double q = 0.0;
    if (link.joint_index >= 0) {
      q = s.q_rad[link.joint_index];
    } else if (link.revolute) {
      q = k < s.passive_q_rad.size() ? s.passive_q_rad[k] : 0.0;
      ++k;
    }
    poses[i] = poses[link.parent] * link.joint_origin * Eigen::AngleAxisd(q, link.axis);
  }
  return poses;
}

std::array<Eigen::Vector3d, kNumPads> PadContactPoints(const BodyModel& model,
                                                      const FloatingState& state) {
  std::array<Eigen::Vector3d, kNumPads> out;
  out.fill(Eigen::Vector3d::Zero());
  const std::vector<Eigen::Isometry3d> poses = FloatingKinematics(model, state);
  for (size_t i = 0; i < model.links.size(); ++i) {
    for (const Collider& c : model.links[i].colliders) {
      if (c.role != ContactRole::kPad) continue;
      out[c.pad_index] = poses[i] * c.position_m - Eigen::Vector3d(0.0, 0.0, c.radius_m);
    }
  }
  return out;
}

Eigen::Vector2d PadCop(const ContactReport& report,
                       const std::array<Eigen::Vector3d, kNumPads>& pad_points, int side) {
  double fz = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int i = 0; i < kNumPads; ++i) {
    if (side >= 0 && i / 3 != side) continue;
    const double f = report.pad_force_N[i].z();
    fz += f;
    moment += f * pad_points[i].head<2>();
  }
  return fz > 1.0 ? Eigen::Vector2d(moment / fz) : Eigen::Vector2d::Zero();
}

FloatingState Body3dStandingState(const BodyModel& model, const Environment& env,
                                  double ankle_x_m) {
  FloatingState s;
  s.passive_q_rad.assign(model.PassiveLinks().size(), 0.0);
  s.passive_qd_radps.assign(s.passive_q_rad.size(), 0.0);
  const std::array<Eigen::Vector3d, kNumPads> pads = PadContactPoints(model, s);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : pads) lowest = std::min(lowest, p.z());
  // the ankle axis (the talus link's origin) of the left leg
  double ankle_x = 0.0;
  const std::vector<Eigen::Isometry3d> poses = FloatingKinematics(model, s);
  for (size_t i = 0; i < model.links.size(); ++i) {
    if (model.links[i].joint_index == 2) ankle_x = poses[i].translation().x();
  }
  s.root_position_m = Eigen::Vector3d(ankle_x_m - ankle_x, 0.0, env.floor_z_m - lowest);
  return s;
}

}  // namespace halemu::emu
