// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "halemu/emu/physics_backend.hpp"

/// The firmware's body model fitted to an emulated wearer, as a clinician fits the suit to a
/// patient: the segment masses, centre-of-mass distances and lengths of the firmware's
/// three-link sagittal model ((13)-(17) of docs/controller.md) computed from the body the
/// plant simulates, so a scenario can give the firmware the wearer's own figures instead of
/// the paper's Table 1. Output is firmware parameter names and values (the firmware params
/// file contract, docs/firmware-process.md); the emulator links no firmware code.
namespace halemu::emu {

/// One fitted firmware parameter: its name in the firmware params file and its value.
using FittedParam = std::pair<std::string, double>;

/// How well the firmware's point-on-axis model can represent this body.
struct FitResidual {
  /// Largest distance of a lumped segment CoM from its segment axis (the firmware model
  /// puts each CoM on the axis), m.
  double max_off_axis_m = 0.0;
  std::string worst_segment;  ///< "shank", "thigh" or "hat"
};

/// Fits the firmware's model to `body` (links pelvis, thigh_l, shank_l, foot_l from
/// LoadBodyModel; the left leg stands for both, the body is symmetric): per leg shank and
/// thigh mass with every suit part lumped on them, CoM distances from the ankle and the knee
/// along the segment axis, lengths; the HAT (pelvis link: trunk, head, arms, waist suit parts)
/// mass and its CoM distance above the hip; total mass; suit part masses 0 (lumped into the
/// segments). Throws std::runtime_error naming the missing link if the body lacks one.
std::vector<FittedParam> FitFirmwareModel(const BodyModel& body, FitResidual* residual = nullptr);

/// The fit as a firmware params file (YAML map, one `name: value` per line, a header naming
/// `source`), what worlds/firmware/*.yaml hold.
std::string FittedParamsYaml(const std::vector<FittedParam>& fit, const std::string& source);

}  // namespace halemu::emu

namespace halemu::emu {

/// The automatic fit of one wearer (`halemu population`): the body the plant would generate
/// for this height and mass (WearerBodyParams), fitted as FitFirmwareModel does, as a params
/// file text naming `source`; *lower_leg_m receives his lower-leg length (floor to knee axis,
/// standing: what a clinic sets the chair height against), if not null.
std::string FitFirmwareForWearer(double height_m, double mass_kg, const std::string& source,
                                 double* lower_leg_m = nullptr);

}  // namespace halemu::emu
