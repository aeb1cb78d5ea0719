// SPDX-License-Identifier: MIT
// Body parameters (de Leva 1996 segments scaled to the wearer, HAL suit parts) and the URDF
// generated from them. Every number's source is in docs/model.md.
#include <tinyxml2.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "halemu/emu/body.hpp"
#include "body_segments.hpp"
#include "segment_tables.hpp"
#include "urdf_elements.hpp"

namespace halemu::emu {
namespace {

using namespace urdfw;  // NOLINT: the writer's element helpers

// Rejects a parameter outside its range, naming the field.
void RequireRange(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw std::invalid_argument("BodyParams." + std::string(field) + " = " + Num(v) +
                                " is outside the allowed range [" + Num(lo) + ", " + Num(hi) + "]");
  }
}


void ValidateParts(const char* field, const std::vector<SuitPart>& parts) {
  for (const SuitPart& p : parts) {
    const std::string f = std::string(field) + "[" + p.name + "]";
    if (p.name.empty())
      throw std::invalid_argument(std::string("BodyParams.") + field + ": a suit part has no name");
    RequireRange((f + ".mass_kg").c_str(), p.mass_kg, 1e-3, 30.0);
    for (int i = 0; i < 3; ++i) RequireRange((f + ".size_m").c_str(), p.size_m[i], 1e-3, 2.0);
  }
}

void Validate(const BodyParams& p) {
  RequireRange("height_m", p.height_m, 1.2, 2.2);
  RequireRange("mass_kg", p.mass_kg, 30.0, 150.0);
  RequireRange("thigh_length_m", p.thigh_length_m, 0.2, 0.7);
  RequireRange("shank_length_m", p.shank_length_m, 0.2, 0.7);
  RequireRange("hip_half_width_m", p.hip_half_width_m, 0.03, 0.25);
  RequireRange("foot_length_m", p.foot_length_m, 0.12, 0.40);
  RequireRange("ankle_height_m", p.ankle_height_m, 0.03, 0.20);
  RequireRange("pad_radius_m", p.pad_radius_m, 0.002, 0.05);
  for (int i = 0; i < 3; ++i) {
    RequireRange("pad_x_m", p.pad_x_m[i], -p.foot_length_m, p.foot_length_m);
    RequireRange("lower_rad", p.lower_rad[i], -kPi, kPi);
    RequireRange("upper_rad", p.upper_rad[i], p.lower_rad[i], kPi);
    RequireRange("effort_Nm", p.effort_Nm[i], 0.0, 1000.0);
  }
  RequireRange("seat_buttock.radius_m", p.seat_buttock.radius_m, 0.01, 0.3);
  RequireRange("seat_thigh.radius_m", p.seat_thigh.radius_m, 0.01, 0.3);
  RequireRange("velocity_radps", p.velocity_radps, 0.0, 100.0);
  ValidateParts("pelvis_suit", p.pelvis_suit);
  ValidateParts("thigh_suit", p.thigh_suit);
  ValidateParts("shank_suit", p.shank_suit);
  ValidateParts("foot_suit", p.foot_suit);
}

// Head + arms + trunk lumped in the pelvis frame (mid-hip point), arms hanging at the sides.
MassBlock HatBlock(const BodyParams& p) {
  using namespace deleva;
  const double h = p.height_m;
  const double mass = p.mass_kg;
  MassBlock b;
  // trunk: mid-hip (distal) to cervicale (proximal), the head on top of it
  AddTrunkAndHead(&b, h, mass);
  // both arms hanging straight down from the shoulder joint centres
  double z = kShoulderHeightRatio * h;
  for (const Segment* s : {&kUpperArm, &kForearm, &kHand}) {
    const double l = s->length_ratio * h;
    const double m2 = 2.0 * s->mass_fraction * mass;
    AddToBlock(&b, m2, {0.0, 0.0, z - s->com_fraction * l},
               RadiiInertia(m2, s->r_frontal * l, s->r_sagittal * l, s->r_longitudinal * l));
    z -= l;
  }
  return b;
}

}  // namespace

BodyParams WearerBodyParams(double height_m, double mass_kg) {
  BodyParams p;
  p.height_m = height_m;
  p.mass_kg = mass_kg;
  RequireRange("height_m", height_m, 1.2, 2.2);
  RequireRange("mass_kg", mass_kg, 30.0, 150.0);
  const double h = height_m;

  // leg geometry: Winter (2009) proportions of stature
  p.thigh_length_m = deleva::kThighLengthRatio * h;
  p.shank_length_m = deleva::kShankLengthRatio * h;
  p.hip_half_width_m = deleva::kHipHalfWidthRatio * h;
  p.foot_length_m = deleva::kFootLengthRatio * h;
  p.ankle_height_m = deleva::kAnkleHeightRatio * h + deleva::kSoleThickness_m;

  // FRF pads scale with the foot (layout given for the 0.24 m foot)
  const double foot_scale = p.foot_length_m / 0.24;
  p.pad_x_m = {0.18 * foot_scale, 0.13 * foot_scale, -0.05 * foot_scale};
  p.pad_radius_m = 0.012;

  // seat spheres scale with the thigh (the default numbers are for the 0.392 m thigh)
  const double thigh_scale = p.thigh_length_m / 0.392;
  p.seat_buttock = {Eigen::Vector3d(-0.03, 0.0, -0.04) * thigh_scale, 0.065 * thigh_scale};
  p.seat_thigh = {Eigen::Vector3d(0.0, 0.0, -0.20) * thigh_scale, 0.055 * thigh_scale};

  // HAL lower-limb suit: engineering estimates (docs/model.md), positions scale with segments
  const double lt = p.thigh_length_m;
  const double ls = p.shank_length_m;
  const double lf = p.foot_length_m;
  p.pelvis_suit = {
      {"waist_frame", 1.5, {-0.06, 0.0, 0.08}, {0.14, 0.36, 0.08}},
      {"control_box", 3.0, {-0.15, 0.0, 0.14}, {0.08, 0.24, 0.16}},
  };
  p.thigh_suit = {
      {"hip_unit", 1.5, {0.0, 0.0, 0.0}, {0.10, 0.05, 0.10}},
      {"thigh_frame", 1.0, {0.0, 0.0, -0.5 * lt}, {0.04, 0.02, 0.8 * lt}},
  };
  p.shank_suit = {
      {"knee_unit", 1.2, {0.0, 0.0, 0.0}, {0.10, 0.05, 0.10}},
      {"shank_frame", 0.8, {0.0, 0.0, -0.5 * ls}, {0.04, 0.02, 0.8 * ls}},
  };
  p.foot_suit = {
      {"ankle_unit", 0.5, {0.0, 0.0, 0.0}, {0.08, 0.04, 0.08}},
      {"foot_plate",
       0.7,
       {-0.05 * foot_scale + 0.5 * lf, 0.0, -p.ankle_height_m + 0.01},
       {0.9 * lf, 0.10, 0.02}},
  };
  return p;
}

BodyParams DefaultBodyParams() { return WearerBodyParams(1.60, 68.0); }

double SuitMass(const BodyParams& params) {
  double m = 0.0;
  for (const SuitPart& s : params.pelvis_suit) m += s.mass_kg;
  for (const auto* leg : {&params.thigh_suit, &params.shank_suit, &params.foot_suit}) {
    for (const SuitPart& s : *leg) m += 2.0 * s.mass_kg;
  }
  return m;
}

std::string BuildBodyUrdf(const BodyParams& p) {
  using namespace deleva;
  Validate(p);
  const double mass = p.mass_kg;
  const double h = p.height_m;
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration("xml version=\"1.0\""));
  doc.InsertEndChild(doc.NewComment(" SPDX-License-Identifier: MIT "));
  const std::string note =
      " Generated by halemu::emu::BuildBodyUrdf (emulator/physics/src/body_urdf.cpp)\n"
      "     for a wearer of " +
      Num(h) + " m, " + Num(mass) + " kg, suit " + Num(SuitMass(p)) +
      " kg. Do not edit: change BodyParams and regenerate\n"
      "     (tests/emulator/physics_body_test.cpp checks this file). Sources: docs/model.md.\n"
      "     Frames: x forward, y left, z up; joint angles flexion positive. <visual> is for\n"
      "     viewers (RViz, Foxglove); the model is the inertials and the named collisions. ";
  doc.InsertEndChild(doc.NewComment(note.c_str()));
  tinyxml2::XMLElement* robot = doc.NewElement("robot");
  robot->SetAttribute("name", "halemu_body");
  doc.InsertEndChild(robot);
  AddMaterials(robot);

  // root: pelvis with head, arms and trunk lumped (de Leva 1996); drawn as a trunk box from
  // the mid-hip point to the cervicale, the head, and both arms hanging at the shoulders
  const MassBlock hat = HatBlock(p);
  tinyxml2::XMLElement* pelvis = AddLink(robot, "pelvis");
  AddInertial(pelvis, hat);
  const double l_trunk = kTrunk.length_ratio * h;
  const double l_head = kHead.length_ratio * h;
  AddVisual(pelvis, "trunk", {0.0, 0.0, 0.5 * l_trunk},
            Box({0.12 * h, 2.0 * p.hip_half_width_m + 0.06 * h, l_trunk}), "skin");
  AddVisual(pelvis, "head", {0.0, 0.0, l_trunk + 0.5 * l_head}, Sphere(0.0625 * h), "skin");
  const double l_arm = (kUpperArm.length_ratio + kForearm.length_ratio) * h;
  for (int side = 0; side < 2; ++side) {
    const double y = (side == 0 ? 1.0 : -1.0) * (p.hip_half_width_m + 0.05 * h);
    AddVisual(pelvis, side == 0 ? "arm_l" : "arm_r",
              {0.0, y, kShoulderHeightRatio * h - 0.5 * l_arm}, Cylinder(0.022 * h, l_arm), "skin");
  }
  AddCollisionSphere(pelvis, "trunk", {0.0, 0.0, 0.19 * h}, 0.08 * h);
  AddCollisionSphere(pelvis, "head",
                     {0.0, 0.0, (kTrunk.length_ratio + 0.5 * kHead.length_ratio) * h}, 0.06 * h);
  for (const SuitPart& part : p.pelvis_suit) {
    AddSuitPart(robot, part, "pelvis", "", part.name == "control_box");
  }

  // legs: thigh, shank, foot per side, suit parts fixed on each segment
  const double lt = p.thigh_length_m;
  const double ls = p.shank_length_m;
  for (int side = 0; side < 2; ++side) {
    const std::string sfx = side == 0 ? "_l" : "_r";
    const double y = side == 0 ? p.hip_half_width_m : -p.hip_half_width_m;

    AddThighLink(robot, sfx, p);
    AddShankLink(robot, sfx, p);
    AddFootLink(robot, sfx, p, {0.0, 0.0, 0.0});

    // joints: hip and ankle flex about -y, the knee about +y (docs/conventions.md)
    struct JointSpec {
      const char* name;
      const char* parent;
      const char* child;
      Eigen::Vector3d origin;
      const char* axis;
      int j;
    };
    const JointSpec joints[3] = {
        {"hip", "pelvis", "thigh", {0.0, y, 0.0}, "0 -1 0", 0},
        {"knee", "thigh", "shank", {0.0, 0.0, -lt}, "0 1 0", 1},
        {"ankle", "shank", "foot", {0.0, 0.0, -ls}, "0 -1 0", 2},
    };
    for (const JointSpec& js : joints) {
      const std::string parent =
          std::string(js.parent) + (std::string(js.parent) == "pelvis" ? "" : sfx);
      tinyxml2::XMLElement* joint =
          AddJoint(robot, js.name + sfx, "revolute", parent, js.child + sfx, js.origin);
      Child(joint, "axis")->SetAttribute("xyz", js.axis);
      tinyxml2::XMLElement* limit = Child(joint, "limit");
      limit->SetAttribute("lower", Num(p.lower_rad[js.j]).c_str());
      limit->SetAttribute("upper", Num(p.upper_rad[js.j]).c_str());
      limit->SetAttribute("effort", Num(p.effort_Nm[js.j]).c_str());
      limit->SetAttribute("velocity", Num(p.velocity_radps).c_str());
    }
    for (const SuitPart& part : p.thigh_suit) AddSuitPart(robot, part, "thigh" + sfx, sfx, false);
    for (const SuitPart& part : p.shank_suit) AddSuitPart(robot, part, "shank" + sfx, sfx, false);
    for (const SuitPart& part : p.foot_suit) AddSuitPart(robot, part, "foot" + sfx, sfx, false);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace halemu::emu
