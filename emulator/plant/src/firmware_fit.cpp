// SPDX-License-Identifier: MIT
#include "halemu/emu/firmware_fit.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "halemu/emu/body.hpp"

namespace halemu::emu {
namespace {

const Link& Need(const BodyModel& body, const char* name) {
  const int i = body.FindLink(name);
  if (i < 0) throw std::runtime_error(std::string("firmware fit: the body has no link '") + name + "'");
  return body.links[static_cast<size_t>(i)];
}

/// Mass-weighted CoM of a link and every fixed child of it (LoadBodyModel already lumps
/// fixed children; this also covers a body that keeps them separate), in the link frame.
void Lump(const BodyModel& body, int index, double* mass_kg, Eigen::Vector3d* com_m) {
  const Link& l = body.links[static_cast<size_t>(index)];
  double m = l.mass_kg;
  Eigen::Vector3d mc = l.mass_kg * l.com_m;
  for (size_t j = 0; j < body.links.size(); ++j) {
    const Link& c = body.links[j];
    if (c.parent == index && !c.revolute) {
      double cm = 0.0;
      Eigen::Vector3d cc;
      Lump(body, static_cast<int>(j), &cm, &cc);
      m += cm;
      mc += cm * (c.joint_origin * cc);
    }
  }
  *mass_kg = m;
  *com_m = m > 0.0 ? Eigen::Vector3d(mc / m) : Eigen::Vector3d::Zero();
}

}  // namespace

std::vector<FittedParam> FitFirmwareModel(const BodyModel& body, FitResidual* residual) {
  const int pelvis_i = 0;
  const Link& thigh = Need(body, "thigh_l");
  const Link& shank = Need(body, "shank_l");
  const Link& foot = Need(body, "foot_l");
  (void)thigh;
  const int thigh_i = body.FindLink("thigh_l");
  const int shank_i = body.FindLink("shank_l");

  // segment axes in the sagittal plane: hip -> knee (thigh frame), knee -> ankle (shank frame)
  const Eigen::Vector3d knee_in_thigh = shank.joint_origin.translation();
  const Eigen::Vector3d ankle_in_shank = foot.joint_origin.translation();
  const double l2 = std::hypot(knee_in_thigh.x(), knee_in_thigh.z());
  const double l1 = std::hypot(ankle_in_shank.x(), ankle_in_shank.z());

  double m_thigh = 0.0, m_shank = 0.0, m_hat = 0.0;
  Eigen::Vector3d c_thigh, c_shank, c_hat;
  Lump(body, thigh_i, &m_thigh, &c_thigh);
  Lump(body, shank_i, &m_shank, &c_shank);
  Lump(body, pelvis_i, &m_hat, &c_hat);

  // distances along each axis, and how far off it the CoM lies (sagittal x-z only)
  auto along = [](const Eigen::Vector3d& c, const Eigen::Vector3d& axis_end) {
    const Eigen::Vector2d a(axis_end.x(), axis_end.z());
    const Eigen::Vector2d p(c.x(), c.z());
    const Eigen::Vector2d u = a.normalized();
    const double s = p.dot(u);
    return std::make_pair(s, (p - s * u).norm());
  };
  const auto [thigh_from_hip, thigh_off] = along(c_thigh, knee_in_thigh);
  const auto [shank_from_knee, shank_off] = along(c_shank, ankle_in_shank);
  // HAT: the firmware puts it on the trunk axis above the hip, the pelvis frame's z
  const double hat_s = c_hat.z();
  const double hat_off = std::abs(c_hat.x());

  if (residual != nullptr) {
    residual->max_off_axis_m = shank_off;
    residual->worst_segment = "shank";
    if (thigh_off > residual->max_off_axis_m) {
      residual->max_off_axis_m = thigh_off;
      residual->worst_segment = "thigh";
    }
    if (hat_off > residual->max_off_axis_m) {
      residual->max_off_axis_m = hat_off;
      residual->worst_segment = "hat";
    }
  }

  return {
      {"shank_mass_kg", m_shank},
      {"shank_com_m", l1 - shank_from_knee},
      {"shank_length_m", l1},
      {"thigh_mass_kg", m_thigh},
      {"thigh_com_m", l2 - thigh_from_hip},
      {"thigh_length_m", l2},
      {"hat_mass_kg", m_hat},
      {"hat_com_m", hat_s},
      {"suit_shank_mass_kg", 0.0},
      {"suit_thigh_mass_kg", 0.0},
      {"suit_waist_mass_kg", 0.0},
      {"total_mass_kg", body.TotalMass()},
  };
}

std::string FittedParamsYaml(const std::vector<FittedParam>& fit, const std::string& source) {
  std::string out = "# Firmware body model fitted to " + source +
                    " (halemu::emu::FitFirmwareModel): segment masses with the suit parts\n"
                    "# lumped on them, CoM distances along each segment, lengths.\n";
  char line[128];
  for (const auto& [name, value] : fit) {
    std::snprintf(line, sizeof line, "%s: %.4f\n", name.c_str(), value);
    out += line;
  }
  return out;
}

}  // namespace halemu::emu

namespace halemu::emu {

std::string FitFirmwareForWearer(double height_m, double mass_kg, const std::string& source,
                                 double* lower_leg_m) {
  const BodyModel body =
      LoadBodyModel(BuildBodyUrdf(WearerBodyParams(height_m, mass_kg)), source + " (generated)");
  if (lower_leg_m != nullptr) {
    const int shank = body.FindLink("shank_l");
    if (shank < 0) throw std::runtime_error("firmware fit: the body has no link 'shank_l'");
    const BodyState standing = StandingState(body, Environment{}, 0.0);
    *lower_leg_m = ForwardKinematics(body, standing)[static_cast<size_t>(shank)].translation().z();
  }
  return FittedParamsYaml(FitFirmwareModel(body), source);
}

}  // namespace halemu::emu
