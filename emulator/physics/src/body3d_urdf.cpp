// SPDX-License-Identifier: MIT
// The 3-D wearer's parameters and the URDF generated from them (issue 18, first slice).
// Segments, suit parts and the sagittal chain as the planar body (body_urdf.cpp); the
// passive joints' figures and their sources: docs/model.md, "The 3-D body".
#include <tinyxml2.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "halemu/emu/body3d.hpp"
#include "body_segments.hpp"
#include "segment_tables.hpp"
#include "urdf_elements.hpp"

namespace halemu::emu {
namespace {

using namespace urdfw;  // NOLINT: the writer's element helpers

constexpr double kDeg = kPi / 180.0;

void RequireRange(const std::string& field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw std::invalid_argument("Body3dParams." + field + " = " + Num(v) +
                                " is outside the allowed range [" + Num(lo) + ", " + Num(hi) + "]");
  }
}

void ValidateSpec(const std::string& name, const PassiveJointSpec& s) {
  RequireRange(name + ".law.stiffness_Nm_per_rad", s.law.stiffness_Nm_per_rad, 0.0, 1e5);
  RequireRange(name + ".law.damping_Nms_per_rad", s.law.damping_Nms_per_rad, 0.0, 1e3);
  RequireRange(name + ".law.stop_stiffness_Nm_per_rad", s.law.stop_stiffness_Nm_per_rad, 0.0, 1e6);
  RequireRange(name + ".law.stop_damping_Nms_per_rad", s.law.stop_damping_Nms_per_rad, 0.0, 1e4);
  RequireRange(name + ".lower_rad", s.lower_rad, -kPi, kPi);
  RequireRange(name + ".upper_rad", s.upper_rad, s.lower_rad, kPi);
  RequireRange(name + ".law.rest_rad", s.law.rest_rad, s.lower_rad, s.upper_rad);
}

PassiveJointSpec Spec(double k, double c, double lower_deg, double upper_deg, double k_stop,
                      double c_stop) {
  PassiveJointSpec s;
  s.law.stiffness_Nm_per_rad = k;
  s.law.damping_Nms_per_rad = c;
  s.law.stop_stiffness_Nm_per_rad = k_stop;
  s.law.stop_damping_Nms_per_rad = c_stop;
  s.lower_rad = lower_deg * kDeg;
  s.upper_rad = upper_deg * kDeg;
  return s;
}

// A revolute joint with its axis and limits; a passive one also gets its law.
void AddRevolute(tinyxml2::XMLElement* robot, const std::string& name, const std::string& parent,
                 const std::string& child, const Eigen::Vector3d& origin, const Eigen::Vector3d& axis,
                 double lower, double upper, double effort, double velocity,
                 const PassiveJointLaw* law) {
  tinyxml2::XMLElement* j = AddJoint(robot, name, "revolute", parent, child, origin);
  Child(j, "axis")->SetAttribute("xyz", Xyz(axis).c_str());
  tinyxml2::XMLElement* limit = Child(j, "limit");
  limit->SetAttribute("lower", Num(lower).c_str());
  limit->SetAttribute("upper", Num(upper).c_str());
  limit->SetAttribute("effort", Num(effort).c_str());
  limit->SetAttribute("velocity", Num(velocity).c_str());
  if (law == nullptr) return;
  tinyxml2::XMLElement* dyn = Child(j, "dynamics");
  dyn->SetAttribute("damping", Num(law->damping_Nms_per_rad).c_str());
  dyn->SetAttribute("friction", "0");
  tinyxml2::XMLElement* p = Child(j, "halemu_passive");
  p->SetAttribute("stiffness", Num(law->stiffness_Nm_per_rad).c_str());
  p->SetAttribute("rest", Num(law->rest_rad).c_str());
  p->SetAttribute("stop_stiffness", Num(law->stop_stiffness_Nm_per_rad).c_str());
  p->SetAttribute("stop_damping", Num(law->stop_damping_Nms_per_rad).c_str());
}

void AddPassive(tinyxml2::XMLElement* robot, const std::string& name, const std::string& parent,
                const std::string& child, const Eigen::Vector3d& origin,
                const Eigen::Vector3d& axis, const PassiveJointSpec& s) {
  AddRevolute(robot, name, parent, child, origin, axis, s.lower_rad, s.upper_rad, 0.0, 10.0,
              &s.law);
}

}  // namespace

Body3dParams WearerBody3dParams(double height_m, double mass_kg) {
  Body3dParams p;
  p.base = WearerBodyParams(height_m, mass_kg);
  const double foot_scale = p.base.foot_length_m / 0.24;
  // toe pad under the hallux (medial), ball pad under the lateral metatarsal heads, heel pad
  // under the calcaneus: a support triangle, scaled with the foot
  p.pad_lateral_m = {-0.02 * foot_scale, 0.02 * foot_scale, 0.0};
  // stiffness, damping, end stops (deg), stop stiffness and damping: docs/model.md
  p.hip_abduction = Spec(600.0, 5.0, -15.0, 30.0, 6000.0, 20.0);
  p.hip_rotation = Spec(40.0, 1.0, -30.0, 30.0, 400.0, 4.0);
  p.subtalar = Spec(150.0, 0.5, -10.0, 20.0, 1500.0, 2.0);
  p.shoulder = Spec(5.0, 2.0, -40.0, 90.0, 100.0, 2.0);
  p.elbow = Spec(1.0, 0.5, 0.0, 140.0, 50.0, 1.0);
  // Winter (2009): biacromial breadth 0.259 H, less the deltoid's soft tissue
  p.shoulder_half_width_m = 0.106 * height_m;
  p.hip_hinge_mass_kg = 0.1;
  return p;
}

std::string BuildBody3dUrdf(const Body3dParams& p3) {
  using namespace deleva;
  const BodyParams& p = p3.base;
  // the planar writer validates the shared part (it throws naming BodyParams' field)
  (void)BuildBodyUrdf(p);
  ValidateSpec("hip_abduction", p3.hip_abduction);
  ValidateSpec("hip_rotation", p3.hip_rotation);
  ValidateSpec("subtalar", p3.subtalar);
  ValidateSpec("shoulder", p3.shoulder);
  ValidateSpec("elbow", p3.elbow);
  for (int i = 0; i < 3; ++i) {
    RequireRange("pad_lateral_m", p3.pad_lateral_m[i], -0.08, 0.08);
  }
  RequireRange("shoulder_half_width_m", p3.shoulder_half_width_m, 0.05, 0.4);
  RequireRange("hip_hinge_mass_kg", p3.hip_hinge_mass_kg, 0.01, 2.0);
  RequireRange("leg_mass_scale[0]", p3.leg_mass_scale[0], 0.5, 2.0);
  RequireRange("leg_mass_scale[1]", p3.leg_mass_scale[1], 0.5, 2.0);
  if (p.thigh_suit.empty() || p.foot_suit.empty()) {
    throw std::invalid_argument(
        "Body3dParams.base: thigh_suit and foot_suit need their power unit first (hip_unit, "
        "ankle_unit)");
  }

  const double mass = p.mass_kg;
  const double h = p.height_m;
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration("xml version=\"1.0\""));
  doc.InsertEndChild(doc.NewComment(" SPDX-License-Identifier: MIT "));
  const std::string note =
      " Generated by halemu::emu::BuildBody3dUrdf (emulator/physics/src/body3d_urdf.cpp)\n"
      "     for a wearer of " +
      Num(h) + " m, " + Num(mass) +
      " kg: the 3-D body (issue 18). Do not edit: change Body3dParams and\n"
      "     regenerate (write_body_urdf --3d; tests/emulator/physics_3d_body_test.cpp checks\n"
      "     this file). Sources: docs/model.md, \"The 3-D body\". Frames: x forward, y left,\n"
      "     z up; sagittal angles flexion positive, abduction, internal rotation and\n"
      "     inversion positive. <halemu_passive> is the passive joints' law (halemu's own\n"
      "     element; other URDF readers ignore it). ";
  doc.InsertEndChild(doc.NewComment(note.c_str()));
  tinyxml2::XMLElement* robot = doc.NewElement("robot");
  robot->SetAttribute("name", "halemu_body_3d");
  doc.InsertEndChild(robot);
  AddMaterials(robot);

  // pelvis: trunk and head lumped (the arms are their own links here)
  MassBlock hat;
  const double l_trunk = kTrunk.length_ratio * h;
  const double l_head = kHead.length_ratio * h;
  AddTrunkAndHead(&hat, h, mass);
  tinyxml2::XMLElement* pelvis = AddLink(robot, "pelvis");
  AddInertial(pelvis, hat);
  AddVisual(pelvis, "trunk", {0.0, 0.0, 0.5 * l_trunk},
            Box({0.12 * h, 2.0 * p.hip_half_width_m + 0.06 * h, l_trunk}), "skin");
  AddVisual(pelvis, "head", {0.0, 0.0, l_trunk + 0.5 * l_head}, Sphere(0.0625 * h), "skin");
  AddCollisionSphere(pelvis, "trunk", {0.0, 0.0, 0.19 * h}, 0.08 * h);
  AddCollisionSphere(pelvis, "head", {0.0, 0.0, (kTrunk.length_ratio + 0.5 * kHead.length_ratio) * h},
                     0.06 * h);
  for (const SuitPart& part : p.pelvis_suit) {
    AddSuitPart(robot, part, "pelvis", "", part.name == "control_box");
  }

  const double lt = p.thigh_length_m;
  const double ls = p.shank_length_m;
  for (int side = 0; side < 2; ++side) {
    const std::string sfx = side == 0 ? "_l" : "_r";
    const double lat = side == 0 ? 1.0 : -1.0;  // +y is lateral for the left side
    const double y = lat * p.hip_half_width_m;
    // this side's leg segments (an asymmetric wearer: leg_mass_scale)
    BodyParams leg = p;
    leg.mass_kg = p.mass_kg * p3.leg_mass_scale[static_cast<std::size_t>(side)];

    // hip: flexion (actuated, pelvis-fixed axis) -> ab/adduction -> rotation (passive)
    AddLink(robot, "hip_flex" + sfx);  // mass: the hip power unit (fixed child)
    AddSuitPart(robot, p.thigh_suit.front(), "hip_flex" + sfx, sfx, false);
    tinyxml2::XMLElement* hinge = AddLink(robot, "hip_abd" + sfx);
    MassBlock hinge_block;
    const double r_hinge = 0.03;
    AddToBlock(&hinge_block, p3.hip_hinge_mass_kg, Eigen::Vector3d::Zero(),
               Eigen::Matrix3d::Identity() * 0.4 * p3.hip_hinge_mass_kg * r_hinge * r_hinge);
    AddInertial(hinge, hinge_block);
    AddVisual(hinge, "hip_hinge" + sfx, Eigen::Vector3d::Zero(), Sphere(r_hinge), "unit");

    AddThighLink(robot, sfx, leg);
    for (size_t i = 1; i < p.thigh_suit.size(); ++i) {
      AddSuitPart(robot, p.thigh_suit[i], "thigh" + sfx, sfx, false);
    }

    AddShankLink(robot, sfx, leg);
    for (const SuitPart& part : p.shank_suit) AddSuitPart(robot, part, "shank" + sfx, sfx, false);

    // ankle: plantar/dorsiflexion (actuated) -> talus -> subtalar inversion (passive) -> foot
    AddLink(robot, "talus" + sfx);  // mass: the ankle power unit (fixed child)
    AddSuitPart(robot, p.foot_suit.front(), "talus" + sfx, sfx, false);
    AddFootLink(robot, sfx, leg,
                {lat * p3.pad_lateral_m[0], lat * p3.pad_lateral_m[1], lat * p3.pad_lateral_m[2]});
    for (size_t i = 1; i < p.foot_suit.size(); ++i) {
      AddSuitPart(robot, p.foot_suit[i], "foot" + sfx, sfx, false);
    }

    // arms: passive shoulder and elbow flexion, the hand fixed to the forearm
    const double l_ua = kUpperArm.length_ratio * h;
    const double l_fa = kForearm.length_ratio * h;
    const double l_hand = kHand.length_ratio * h;
    tinyxml2::XMLElement* upper = AddLink(robot, "upper_arm" + sfx);
    AddInertial(upper, HangingSegment(kUpperArm, mass, l_ua));
    AddVisual(upper, "upper_arm" + sfx, {0.0, 0.0, -0.5 * l_ua}, Cylinder(0.022 * h, l_ua), "skin");
    tinyxml2::XMLElement* fore = AddLink(robot, "forearm" + sfx);
    MassBlock fore_block = HangingSegment(kForearm, mass, l_fa);
    const MassBlock hand = HangingSegment(kHand, mass, l_hand);
    AddToBlock(&fore_block, hand.m, hand.com + Eigen::Vector3d(0.0, 0.0, -l_fa), hand.inertia);
    AddInertial(fore, fore_block);
    AddVisual(fore, "forearm" + sfx, {0.0, 0.0, -0.5 * l_fa}, Cylinder(0.018 * h, l_fa), "skin");
    AddVisual(fore, "hand_drawn" + sfx, {0.0, 0.0, -l_fa - 0.5 * l_hand}, Sphere(0.5 * l_hand),
              "skin");
    AddCollisionSphere(fore, "hand" + sfx, {0.0, 0.0, -l_fa - 0.5 * l_hand}, 0.35 * l_hand);

    // the joints (axes: docs/model.md, "The 3-D body", conventions)
    AddRevolute(robot, "hip" + sfx, "pelvis", "hip_flex" + sfx, {0.0, y, 0.0}, {0.0, -1.0, 0.0},
                p.lower_rad[0], p.upper_rad[0], p.effort_Nm[0], p.velocity_radps, nullptr);
    AddPassive(robot, "hip_abd" + sfx, "hip_flex" + sfx, "hip_abd" + sfx, Eigen::Vector3d::Zero(),
               {lat, 0.0, 0.0}, p3.hip_abduction);
    AddPassive(robot, "hip_rot" + sfx, "hip_abd" + sfx, "thigh" + sfx, Eigen::Vector3d::Zero(),
               {0.0, 0.0, -lat}, p3.hip_rotation);
    AddRevolute(robot, "knee" + sfx, "thigh" + sfx, "shank" + sfx, {0.0, 0.0, -lt},
                {0.0, 1.0, 0.0}, p.lower_rad[1], p.upper_rad[1], p.effort_Nm[1], p.velocity_radps,
                nullptr);
    AddRevolute(robot, "ankle" + sfx, "shank" + sfx, "talus" + sfx, {0.0, 0.0, -ls},
                {0.0, -1.0, 0.0}, p.lower_rad[2], p.upper_rad[2], p.effort_Nm[2], p.velocity_radps,
                nullptr);
    AddPassive(robot, "subtalar" + sfx, "talus" + sfx, "foot" + sfx, Eigen::Vector3d::Zero(),
               {-lat, 0.0, 0.0}, p3.subtalar);
    AddPassive(robot, "shoulder" + sfx, "pelvis", "upper_arm" + sfx,
               {0.0, lat * p3.shoulder_half_width_m, kShoulderHeightRatio * h}, {0.0, -1.0, 0.0},
               p3.shoulder);
    AddPassive(robot, "elbow" + sfx, "upper_arm" + sfx, "forearm" + sfx, {0.0, 0.0, -l_ua},
               {0.0, -1.0, 0.0}, p3.elbow);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace halemu::emu
