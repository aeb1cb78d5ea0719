// SPDX-License-Identifier: MIT
#include "halemu/emu/fault_spec.hpp"

#include <cmath>

namespace halemu::emu {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRad = M_PI / 180.0;
constexpr double kMs = 1e-3;
constexpr double kG = 9.80665;

using K = FaultTargetKind;
const std::vector<K> kUnits{K::kUnit};
const std::vector<K> kShoes{K::kShoe};
const std::vector<K> kNodes{K::kUnit, K::kShoe, K::kAccel, K::kEstop, K::kCommand};

struct Name {
  const char* name;
  K kind;
  int index;
};
const Name kTargetNames[] = {
    {"hip_l", K::kUnit, 0},  {"knee_l", K::kUnit, 1},   {"ankle_l", K::kUnit, 2},
    {"hip_r", K::kUnit, 3},  {"knee_r", K::kUnit, 4},   {"ankle_r", K::kUnit, 5},
    {"shoe_l", K::kShoe, 0}, {"shoe_r", K::kShoe, 1},   {"accel", K::kAccel, 0},
    {"estop", K::kEstop, 0}, {"cmd_l", K::kCommand, 0}, {"cmd_r", K::kCommand, 1},
    {"all", K::kAll, 0},     {"wearer", K::kWearer, 0}, {"knee_l", K::kKnee, 0},
    {"knee_r", K::kKnee, 1}, {"knees", K::kKnee, 2},    {"chair", K::kChair, 0},
};

FaultParamDef P(const char* name, const char* unit, double lo, double hi, double def,
                double to_si = 1.0) {
  return FaultParamDef{name, unit, lo, hi, def, to_si, {}};
}
FaultParamDef W(const char* name, std::vector<const char*> words, double def) {
  return FaultParamDef{name, "", 0.0, static_cast<double>(words.size() - 1), def, 1.0, words};
}
const std::vector<const char*> kNodeWords{"hip_l",   "knee_l", "ankle_l", "hip_r", "knee_r",
                                          "ankle_r", "shoe_l", "shoe_r",  "accel", "estop"};
}  // namespace

double FaultSpec::Param(const std::string& name) const {
  const auto it = params.find(name);
  return it == params.end() ? kNaN : it->second;
}

std::string FaultSpec::Label() const { return id + "@" + target; }

const std::vector<FaultRowDef>& FaultCatalogue() {
  static const std::vector<FaultRowDef> kRows = {
      {"S1", "joint angle stuck", kUnits, {{"", {}}}},
      {"S2", "angle offset step", kUnits, {{"", {P("offset_deg", "deg", -60, 60, 15, kRad)}}}},
      {"S3", "angle drift", kUnits, {{"", {P("rate_deg_per_s", "deg/s", -20, 20, 2, kRad)}}}},
      {"S4",
       "pot noise, spikes, bit flips",
       kUnits,
       {{"noise", {P("noise_counts", "counts", 0, 500, 50)}},
        {"spike", {P("probability", "", 0, 1, 0.01), P("spike_deg", "deg", -180, 180, 30, kRad)}},
        {"bitflip", {P("probability", "", 0, 1, 0.01), P("bit", "", 0, 11, -1)}}}},
      {"S5",
       "pot open / short / dropout / slow",
       kUnits,
       {{"open", {}},
        {"short", {}},
        {"dropout", {}},
        {"slow", {P("period_ms", "ms", 2, 1000, 20, kMs)}}}},
      {"S6",
       "FRF pad stuck at 0, saturated or frozen",
       kShoes,
       {{"saturated", {W("pad", {"toe", "ball", "heel"}, 2)}},
        {"zero", {W("pad", {"toe", "ball", "heel"}, 2)}},
        {"frozen", {W("pad", {"toe", "ball", "heel"}, 2)}}}},
      {"S7",
       "FRF offset / drift",
       kShoes,
       {{"", {P("offset_N", "N", -1000, 1000, 80), P("drift_N_per_s", "N/s", -500, 500, 0)}}}},
      {"S8", "shoe node lost", kShoes, {{"", {}}}},
      {"S9",
       "accelerometer bias / stuck / noise / dropout",
       {K::kAccel},
       {{"bias", {P("bias_g", "g", -2, 2, 0.3, kG)}},
        {"stuck", {}},
        {"noise", {P("noise_mps2", "m/s^2", 0, 50, 3)}},
        {"dropout", {}}}},
      {"A1",
       "motor runaway",
       kUnits,
       {{"",
         {P("torque_Nm", "N m", -300, 300, kNaN), W("ignores_disable", {"false", "true"}, 0)}}}},
      {"A2", "over-current", kUnits, {{"overcurrent", {P("factor", "", 1, 5, 1.5)}}}},
      {"A3",
       "loss of torque",
       kUnits,
       {{"", {P("fraction", "", 0, 1, 0), W("current", {"follows", "commanded"}, 0)}}}},
      {"A4",
       "wrong direction or gear ratio",
       kUnits,
       {{"direction", {}}, {"gear", {P("ratio", "", 0.1, 3, 0.5)}}}},
      {"A5", "power unit reboots", kUnits, {{"", {P("boot_ms", "ms", 1, 5000, 200, kMs)}}}},
      {"A6", "over-temperature derating", kUnits, {{"", {P("derate", "", 0, 1, 0.5)}}}},
      {"A7",
       "unit safe state lost: the watchdog cuts torque only (no brake, no hold)",
       {K::kUnit, K::kAll},
       {{"", {}}}},
      {"B1", "frames lost", kNodes, {{"", {P("count", "frames", 1, 1000, 1)}}}},
      {"B2", "node silent", kNodes, {{"", {}}}},
      {"B3", "frames delayed", kNodes, {{"", {P("delay_ms", "ms", 1, 1000, 3, kMs)}}}},
      {"B4",
       "duplicate / reorder / stale repeat",
       kNodes,
       {{"duplicate", {}}, {"reorder", {}}, {"stale", {P("age_frames", "frames", 1, 15, 4)}}}},
      {"B5",
       "payload corrupted behind a valid CAN CRC",
       kNodes,
       {{"", {P("bits", "bits", 1, 16, 1), P("probability", "", 0, 1, 1)}}}},
      {"B6", "masquerade / wrong identifier", kNodes, {{"", {W("as", kNodeWords, 1)}}}},
      {"B7", "bad DLC", kNodes, {{"", {P("dlc", "bytes", 0, 64, 0)}}}},
      {"B8",
       "error frames: error passive, bus off",
       kNodes,
       {{"", {P("probability", "", 0, 1, 1), P("restart_ms", "ms", 0, 10000, 100, kMs)}}}},
      {"B9",
       "babbling node",
       {K::kUnit, K::kShoe, K::kAccel, K::kEstop},
       {{"", {P("flood_id", "", 0, 0x7FF, 0x001)}}}},
      {"B10", "asymmetric receipt", {K::kCommand}, {{"", {}}}},
      {"P1",
       "battery sag / brown-out",
       {K::kAll},
       {{"",
         {P("torque_fraction", "", 0, 1, 0.5), W("brownout", {"false", "true"}, 0),
          P("boot_ms", "ms", 1, 5000, 200, kMs)}}}},
      {"P2", "total power loss", {K::kAll}, {{"", {}}}},
      {"P4",
       "power lost, then restored",
       {K::kAll},
       {{"", {P("off_ms", "ms", 1, 10000, 500, kMs), P("boot_ms", "ms", 1, 5000, 200, kMs)}}}},
      {"W1", "wearer leans back / aborts", {K::kWearer}, {{"", {P("force_N", "N", 0, 600, 150)}}}},
      {"W2", "spasm at the knee", {K::kKnee}, {{"", {P("torque_Nm", "N m", -80, 80, -30)}}}},
      {"W3", "emergency stop", {K::kEstop}, {{"", {}}}},
      {"W5",
       "chair missing or moved",
       {K::kChair},
       {{"missing", {}}, {"moved", {P("dx_m", "m", -0.5, 0.5, -0.15)}}}},
  };
  return kRows;
}

const FaultRowDef* FindFaultRow(const std::string& id) {
  for (const FaultRowDef& row : FaultCatalogue()) {
    if (id == row.id) return &row;
  }
  return nullptr;
}

const std::map<std::string, std::string>& UnsupportedFaultRows() {
  static const std::map<std::string, std::string> kRows = {
      {"F1",
       "a hung or overrunning controller cannot be induced from outside the firmware "
       "process without stopping lockstep"},
      {"F2", "corrupt parameters are the parameter fuzzer's job, not a run-time injection"},
      {"P3", "not a row of the catalogue"},
      {"W4", "cuff loosening needs a compliant cuff, which the body model does not have"},
  };
  return kRows;
}

bool ResolveFaultTarget(const std::string& name, const std::vector<FaultTargetKind>& kinds,
                        FaultTargetKind* kind, int* index) {
  for (const Name& n : kTargetNames) {
    if (name != n.name) continue;
    for (FaultTargetKind k : kinds) {
      if (k == n.kind) {
        *kind = n.kind;
        *index = n.index;
        return true;
      }
    }
  }
  return false;
}

std::string FaultTargetNames(const std::vector<FaultTargetKind>& kinds) {
  std::string out;
  for (const Name& n : kTargetNames) {
    for (FaultTargetKind k : kinds) {
      if (k == n.kind) out += (out.empty() ? "" : ", ") + std::string(n.name);
    }
  }
  return out;
}

}  // namespace halemu::emu
