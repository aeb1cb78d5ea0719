// SPDX-License-Identifier: MIT
#pragma once

#include <tinyxml2.h>

#include <array>
#include <string>

#include "halemu/emu/body.hpp"
#include "segment_tables.hpp"
#include "urdf_elements.hpp"

/// The wearer's segments as both URDF writers build them (internal to emulator/physics): the
/// planar body (body_urdf.cpp) and the 3-D one (body3d_urdf.cpp) share the de Leva blocks and
/// the thigh, shank and foot links; they differ in the joints between them and the arms.
namespace halemu::emu::urdfw {

/// A segment's de Leva block hanging from its proximal joint along -z.
inline MassBlock HangingSegment(const deleva::Segment& seg, double body_mass, double length) {
  MassBlock b;
  const double m = seg.mass_fraction * body_mass;
  AddToBlock(&b, m, {0.0, 0.0, -seg.com_fraction * length},
             RadiiInertia(m, seg.r_frontal * length, seg.r_sagittal * length,
                          seg.r_longitudinal * length));
  return b;
}

/// Adds the trunk (mid-hip to cervicale, CoM from the cervicale) and the head on top of it,
/// de Leva, in the pelvis frame (the mid-hip point).
inline void AddTrunkAndHead(MassBlock* b, double height_m, double body_mass) {
  using namespace deleva;
  const double l_trunk = kTrunk.length_ratio * height_m;
  AddToBlock(b, kTrunk.mass_fraction * body_mass,
             {0.0, 0.0, (1.0 - kTrunk.com_fraction) * l_trunk},
             RadiiInertia(kTrunk.mass_fraction * body_mass, kTrunk.r_frontal * l_trunk,
                          kTrunk.r_sagittal * l_trunk, kTrunk.r_longitudinal * l_trunk));
  const double l_head = kHead.length_ratio * height_m;
  AddToBlock(b, kHead.mass_fraction * body_mass,
             {0.0, 0.0, l_trunk + (1.0 - kHead.com_fraction) * l_head},
             RadiiInertia(kHead.mass_fraction * body_mass, kHead.r_frontal * l_head,
                          kHead.r_sagittal * l_head, kHead.r_longitudinal * l_head));
}

/// The thigh link "thigh<sfx>": de Leva thigh, drawn, its two seat spheres.
inline tinyxml2::XMLElement* AddThighLink(tinyxml2::XMLElement* robot, const std::string& sfx,
                                          const BodyParams& p) {
  const double lt = p.thigh_length_m;
  tinyxml2::XMLElement* link = AddLink(robot, "thigh" + sfx);
  AddInertial(link, HangingSegment(deleva::kThigh, p.mass_kg, lt));
  AddVisual(link, "thigh" + sfx, {0.0, 0.0, -0.5 * lt}, Cylinder(0.045 * p.height_m, lt), "skin");
  AddCollisionSphere(link, "seat_buttock" + sfx, p.seat_buttock.center_m, p.seat_buttock.radius_m);
  AddCollisionSphere(link, "seat_thigh" + sfx, p.seat_thigh.center_m, p.seat_thigh.radius_m);
  return link;
}

/// The shank link "shank<sfx>": de Leva shank, drawn, its knee sphere.
inline tinyxml2::XMLElement* AddShankLink(tinyxml2::XMLElement* robot, const std::string& sfx,
                                          const BodyParams& p) {
  const double ls = p.shank_length_m;
  const double h = p.height_m;
  tinyxml2::XMLElement* link = AddLink(robot, "shank" + sfx);
  AddInertial(link, HangingSegment(deleva::kShank, p.mass_kg, ls));
  AddVisual(link, "shank" + sfx, {0.0, 0.0, -0.5 * ls}, Cylinder(0.03 * h, ls), "skin");
  AddCollisionSphere(link, "knee" + sfx, {0.03 * h / 1.6, 0.0, 0.0}, 0.05 * h / 1.6);
  return link;
}

/// The foot link "foot<sfx>": de Leva foot (heel to toe tip, the heel 5 cm behind the ankle
/// axis scaled; the long axis along x), drawn, and its FRF pads (toe, ball, heel) at
/// p.pad_x_m along and pad_y_m across it, colliders first (a pad's name reads first as its
/// collision), then drawn.
inline tinyxml2::XMLElement* AddFootLink(tinyxml2::XMLElement* robot, const std::string& sfx,
                                         const BodyParams& p, const std::array<double, 3>& pad_y_m) {
  static const char* const kPadNames[3] = {"toe", "ball", "heel"};
  const deleva::Segment& seg = deleva::kFoot;
  const double lf = p.foot_length_m;
  const double heel_x = -0.05 * (p.foot_length_m / 0.24);
  MassBlock foot;
  AddToBlock(&foot, seg.mass_fraction * p.mass_kg,
             {heel_x + seg.com_fraction * lf, 0.0, -0.5 * p.ankle_height_m},
             RadiiInertia(seg.mass_fraction * p.mass_kg, seg.r_longitudinal * lf,
                          seg.r_sagittal * lf, seg.r_frontal * lf));
  tinyxml2::XMLElement* link = AddLink(robot, "foot" + sfx);
  AddInertial(link, foot);
  AddVisual(link, "foot" + sfx, {heel_x + 0.5 * lf, 0.0, -0.5 * p.ankle_height_m},
            Box({lf, 0.375 * lf, p.ankle_height_m}), "skin");
  for (int pad = 0; pad < 3; ++pad) {
    AddCollisionSphere(link, std::string("pad_") + kPadNames[pad] + sfx,
                       {p.pad_x_m[pad], pad_y_m[pad], -p.ankle_height_m + p.pad_radius_m},
                       p.pad_radius_m);
  }
  for (int pad = 0; pad < 3; ++pad) {
    AddVisual(link, std::string("pad_") + kPadNames[pad] + sfx + "_drawn",
              {p.pad_x_m[pad], pad_y_m[pad], -p.ankle_height_m + p.pad_radius_m},
              Sphere(p.pad_radius_m), "pad");
  }
  return link;
}

}  // namespace halemu::emu::urdfw
