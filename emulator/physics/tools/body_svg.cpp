// SPDX-License-Identifier: MIT
// Draws the body model seated on the chair and standing, side view, as SVG (docs/model.md):
//   body_svg > docs/model-postures.svg
// Links are lines between joint origins, CoMs dots sized by mass, colliders in their role's
// colour (FRF pads red, seat blue, other grey), floor and chair seat.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "halemu/emu/body.hpp"

namespace {

using halemu::emu::BodyModel;
using halemu::emu::BodyState;
using halemu::emu::Collider;
using halemu::emu::ContactRole;
using halemu::emu::Environment;

constexpr double kScale = 300.0;  // px per metre
constexpr double kHeight = 1.75;  // drawn world height, m

// World x-z to SVG coordinates, with a horizontal offset per figure.
struct View {
  double offset_x_m;
  double X(double x) const { return (x + offset_x_m) * kScale; }
  double Y(double z) const { return (kHeight - z) * kScale; }
};

void Figure(const BodyModel& model, const BodyState& state, const Environment& env, const View& v,
            const char* title) {
  const std::vector<Eigen::Isometry3d> poses = halemu::emu::ForwardKinematics(model, state);
  std::printf("<text x=\"%.1f\" y=\"%.1f\" font-size=\"16\">%s</text>\n", v.X(-0.35), 20.0, title);
  // floor and chair
  std::printf("<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n",
              v.X(-0.6), v.Y(env.floor_z_m), v.X(0.45), v.Y(env.floor_z_m));
  if (env.chair_present) {
    const Eigen::Vector3d c = env.seat_center_m;
    const Eigen::Vector3d h = env.seat_half_extents_m;
    std::printf(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#d8c8a8\" "
        "stroke=\"#806040\"/>\n",
        v.X(c.x() - h.x()), v.Y(c.z() + h.z()), 2 * h.x() * kScale, 2 * h.z() * kScale);
  }
  // colliders (left side and root only: the right leg coincides in side view)
  for (size_t i = 0; i < model.links.size(); ++i) {
    if (model.links[i].name.size() > 2 &&
        model.links[i].name.compare(model.links[i].name.size() - 2, 2, "_r") == 0) {
      continue;
    }
    for (const Collider& col : model.links[i].colliders) {
      const char* colour = col.role == ContactRole::kPad    ? "#d03030"
                           : col.role == ContactRole::kSeat ? "#3060d0"
                                                            : "#909090";
      const Eigen::Vector3d p = poses[i] * col.position_m;
      if (col.shape == Collider::Shape::kSphere) {
        std::printf("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"none\" stroke=\"%s\"/>\n",
                    v.X(p.x()), v.Y(p.z()), col.radius_m * kScale, colour);
      } else {
        // the box drawn as its rotated x-z rectangle
        std::string points;
        const double sx[4] = {-1, 1, 1, -1};
        const double sz[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d corner =
              poses[i] * (col.position_m + Eigen::Vector3d(sx[k] * col.half_extents_m.x(), 0.0,
                                                           sz[k] * col.half_extents_m.z()));
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.1f,%.1f ", v.X(corner.x()), v.Y(corner.z()));
          points += buf;
        }
        std::printf("<polygon points=\"%s\" fill=\"none\" stroke=\"%s\"/>\n", points.c_str(),
                    colour);
      }
    }
  }
  // segments: parent joint to child joint, and the foot to its toe
  for (size_t i = 1; i < model.links.size(); ++i) {
    const Eigen::Vector3d a = poses[model.links[i].parent].translation();
    const Eigen::Vector3d b = poses[i].translation();
    std::printf(
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\" "
        "stroke-width=\"3\"/>\n",
        v.X(a.x()), v.Y(a.z()), v.X(b.x()), v.Y(b.z()));
  }
  // each foot as its sole line, heel pad to toe pad
  for (size_t i = 1; i < model.links.size(); ++i) {
    double heel = 0.0;
    double toe = 0.0;
    double sole = 0.0;
    for (const Collider& col : model.links[i].colliders) {
      if (col.role != ContactRole::kPad) continue;
      heel = std::min(heel, col.position_m.x());
      toe = std::max(toe, col.position_m.x());
      sole = col.position_m.z() - col.radius_m;
    }
    if (toe == 0.0) continue;
    const Eigen::Vector3d a = poses[i] * Eigen::Vector3d(heel, 0.0, sole);
    const Eigen::Vector3d b = poses[i] * Eigen::Vector3d(toe, 0.0, sole);
    const Eigen::Vector3d ankle = poses[i].translation();
    std::printf(
        "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"none\" "
        "stroke=\"black\"/>\n",
        v.X(a.x()), v.Y(a.z()), v.X(b.x()), v.Y(b.z()), v.X(ankle.x()), v.Y(ankle.z()));
  }
  const Eigen::Vector3d top = poses[0] * Eigen::Vector3d(0.0, 0.0, 0.49);
  const Eigen::Vector3d hip = poses[0].translation();
  std::printf(
      "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\" "
      "stroke-width=\"3\"/>\n",
      v.X(hip.x()), v.Y(hip.z()), v.X(top.x()), v.Y(top.z()));
  // centres of mass: per link and the whole body
  for (size_t i = 0; i < model.links.size(); ++i) {
    const Eigen::Vector3d c = poses[i] * model.links[i].com_m;
    std::printf("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"#208020\"/>\n", v.X(c.x()),
                v.Y(c.z()), 2.0 + 0.25 * std::sqrt(model.links[i].mass_kg) * 2.0);
  }
  const Eigen::Vector3d com = halemu::emu::KinematicCenterOfMass(model, state);
  std::printf(
      "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"6\" fill=\"none\" stroke=\"#208020\" "
      "stroke-width=\"2\"/>\n",
      v.X(com.x()), v.Y(com.z()));
}

}  // namespace

int main() {
  try {
    const BodyModel model = halemu::emu::LoadBodyModel(
        halemu::emu::BuildBodyUrdf(halemu::emu::DefaultBodyParams()), "trial patient");
    const Environment env;
    Environment no_chair = env;
    no_chair.chair_present = false;
    std::printf("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\">\n",
                2.3 * kScale, kHeight * kScale + 20);
    std::printf("<!-- generated by emulator/physics/tools/body_svg.cpp; do not edit -->\n");
    std::printf("<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n");
    Figure(model, halemu::emu::SeatedState(model, env), env, View{0.7},
           "seated (knee 90 deg, on the 45 cm seat)");
    Figure(model, halemu::emu::StandingState(model, no_chair), no_chair, View{1.8}, "standing");
    std::printf(
        "<text x=\"10\" y=\"%.0f\" font-size=\"12\">red: FRF pads, blue: seat "
        "colliders, grey: other colliders, green: link CoMs (ring: whole body)</text>\n",
        kHeight * kScale + 15);
    std::printf("</svg>\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "body_svg: %s\n", e.what());
    return 1;
  }
}
