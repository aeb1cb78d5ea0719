// SPDX-License-Identifier: MIT
// Encodes known physical values with the C++ codec over a few control periods and writes
//   LOG   the frames in candump -l format (classic "ID#DATA", or FD "ID##1DATA" with --fd)
//   JSON  per frame: message name, the physical inputs given to the codec, and the values the
//         C++ codec decodes back
// for dbc_decode_check.py, which decodes LOG with canmatrix and compares.
// usage: protocol_log_writer LOG JSON [--fd]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "halemu/bridge/protocol.hpp"

namespace hb = halemu::bridge;

namespace {

struct Entry {
  hb::Payload payload;
  std::vector<std::pair<std::string, double>> inputs;
};

void Add(std::vector<Entry>* out, hb::PackStatus status, const hb::Payload& p,
         std::vector<std::pair<std::string, double>> inputs) {
  if (status != hb::PackStatus::kOk) {
    std::fprintf(stderr, "protocol_log_writer: pack of 0x%03X: %s\n", p.id, hb::ToString(status));
    std::exit(1);
  }
  out->push_back({p, std::move(inputs)});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: protocol_log_writer LOG JSON [--fd]\n");
    return 2;
  }
  const bool fd = argc > 3 && std::strcmp(argv[3], "--fd") == 0;
  std::vector<Entry> frames;
  hb::Payload p;
  // a rising transfer: five periods of slowly changing, sign-varied values
  for (int k = 0; k < 5; ++k) {
    const auto c = static_cast<uint8_t>(k);
    const double t = 0.001 * k;
    Add(&frames, hb::PackSync({static_cast<uint8_t>(250 + k)}, &p), p,
        {{"SYNC_COUNTER", (250 + k) % 256}});
    for (int u = 0; u < hb::kPowerUnitCount; ++u) {
      hb::PowerUnitStatus pu;
      pu.pot_counts = static_cast<uint16_t>(2048 + 900 - 300 * u + 7 * k);
      pu.current_A = static_cast<float>(-8.5 + 3.1 * u + 0.37 * k);
      pu.torque_estimate_Nm = static_cast<float>(-41.27 + 13.3 * u - 1.11 * k);
      pu.enabled = u != 2;
      pu.fault_code = static_cast<uint8_t>(u == 5 ? 17 : 0);
      pu.alive_counter = c;
      Add(&frames, hb::PackPowerUnitStatus(u, pu, &p), p,
          {{"ENABLED", pu.enabled},
           {"POT_COUNTS", pu.pot_counts},
           {"FAULT_CODE", pu.fault_code},
           {"CURRENT", pu.current_A},
           {"TORQUE_ESTIMATE", pu.torque_estimate_Nm}});
    }
    if (k % 2 == 0) {
      for (int s = 0; s < hb::kShoeCount; ++s) {
        hb::ShoeFrf shoe{{static_cast<float>(120.25 + 40 * s + k), static_cast<float>(260.5 - k),
                          static_cast<float>(999.5 - 300 * s)},
                         static_cast<float>(36.7 + 1.2 * s),
                         static_cast<uint8_t>(s),
                         c};
        Add(&frames, hb::PackShoeFrf(s, shoe, &p), p,
            {{"FRF_TOE", shoe.frf_N[0]},
             {"FRF_BALL", shoe.frf_N[1]},
             {"FRF_HEEL", shoe.frf_N[2]},
             {"AIRBAG_WEIGHT", shoe.airbag_kg},
             {"FAULT_CODE", shoe.fault_code}});
      }
      const double phi = 0.6 - 100 * t;  // trunk pitched forward, rad
      hb::Accelerometer acc{{static_cast<float>(-9.81 * std::sin(phi)), -0.0375F,
                             static_cast<float>(9.81 * std::cos(phi))},
                            0,
                            c};
      Add(&frames, hb::PackAccelerometer(acc, &p), p,
          {{"SPECIFIC_FORCE_X", acc.specific_force_mps2[0]},
           {"SPECIFIC_FORCE_Y", acc.specific_force_mps2[1]},
           {"SPECIFIC_FORCE_Z", acc.specific_force_mps2[2]},
           {"FAULT_CODE", 0}});
    }
    for (int side = 0; side < 2; ++side) {
      hb::TorqueCommand cmd{{static_cast<float>(35.5 - 71 * side), static_cast<float>(-58.07 + k),
                             static_cast<float>(12.34 * (side ? -1 : 1))},
                            {true, side == 0, k > 2},
                            c};
      Add(&frames, hb::PackTorqueCommand(side, cmd, &p), p,
          {{"TORQUE_HIP", cmd.torque_Nm[0]},
           {"TORQUE_KNEE", cmd.torque_Nm[1]},
           {"TORQUE_ANKLE", cmd.torque_Nm[2]},
           {"ENABLE_HIP", cmd.enable[0]},
           {"ENABLE_KNEE", cmd.enable[1]},
           {"ENABLE_ANKLE", cmd.enable[2]}});
    }
  }
  // the slower and event messages once each
  Add(&frames, hb::PackEstop({true, false, 3}, &p), p,
      {{"ESTOP_PRESSED", 1}, {"RESTART_REQUEST", 0}});
  Add(&frames, hb::PackNodeEmergency(hb::Node::kPuKneeR, {true, 0x33, 1}, &p), p,
      {{"FAULT_ACTIVE", 1}, {"FAULT_CODE", 0x33}});
  Add(&frames, hb::PackControllerEmergency({0x00020042U, 2}, &p), p, {{"FAULT_BITS", 0x00020042}});
  Add(&frames, hb::PackHeartbeat(hb::Node::kShoeL, {hb::NodeState::kOperational, 9}, &p), p,
      {{"NODE_STATE", 2}});
  Add(&frames, hb::PackTelemetryState({1, 0, 0x80000000U, 0.1375F, 61.2F}, &p), p,
      {{"PHASE", 1},
       {"REACTION", 0},
       {"FAULT_BITS", 2147483648.0},
       {"COP_X", 0.1375},
       {"COP_PCT", 61.2}});
  Add(&frames, hb::PackTelemetryJointsLeft({{1.234F, 1.571F, -0.087F}, 0.523F}, &p), p,
      {{"HIP_ANGLE", 1.234},
       {"KNEE_ANGLE", 1.571},
       {"ANKLE_ANGLE", -0.087},
       {"TRUNK_ANGLE", 0.523}});
  Add(&frames, hb::PackTelemetryJointsRight({{1.2F, 1.5F, -0.1F}, 0.1234F}, &p), p,
      {{"HIP_ANGLE", 1.2}, {"KNEE_ANGLE", 1.5}, {"ANKLE_ANGLE", -0.1}, {"COP_REF_X", 0.1234}});
  // the references: unsigned fields with an offset, a signed ankle, one ankle without one
  hb::TelemetryJointRefs refs;
  const float ref_rad[6] = {1.402F, 1.718F, 0.214F, -0.3F, 0.05F, 0.0F};
  for (int j = 0; j < 6; ++j) refs.ref_rad[j] = ref_rad[j];
  refs.ankle_valid[0] = true;
  refs.ankle_valid[1] = false;
  Add(&frames, hb::PackTelemetryJointRefs(refs, &p), p,
      {{"HIP_REF_L", 1.402},
       {"KNEE_REF_L", 1.718},
       {"ANKLE_REF_L", 0.214},
       {"ANKLE_REF_L_VALID", 1},
       {"HIP_REF_R", -0.3},
       {"KNEE_REF_R", 0.05},
       {"ANKLE_REF_R", 0.0},
       {"ANKLE_REF_R_VALID", 0}});

  std::FILE* log = std::fopen(argv[1], "w");
  std::FILE* json = std::fopen(argv[2], "w");
  if (log == nullptr || json == nullptr) {
    std::fprintf(stderr, "protocol_log_writer: cannot write %s / %s\n", argv[1], argv[2]);
    return 1;
  }
  std::fprintf(json, "{\"frames\": [\n");
  for (size_t i = 0; i < frames.size(); ++i) {
    const hb::Payload& f = frames[i].payload;
    // candump -l line: (seconds.micro) iface ID#DATA or ID##<flags>DATA
    std::fprintf(log, "(%u.%06u) vcan0 %03X#%s", 1700000000U, static_cast<unsigned>(i * 100), f.id,
                 fd ? "#1" : "");
    for (int b = 0; b < f.dlc; ++b) std::fprintf(log, "%02X", f.data[b]);
    std::fprintf(log, "\n");
    // what the C++ codec itself decodes from these bytes
    const hb::MessageDef* def = nullptr;
    const hb::DecodeStatus st = hb::CheckFrame(f.id, f.data, f.dlc, &def);
    if (st != hb::DecodeStatus::kOk) {
      std::fprintf(stderr, "protocol_log_writer: 0x%03X: %s\n", f.id, hb::ToString(st));
      return 1;
    }
    std::fprintf(json, "  {\"name\": \"%s\", \"id\": %u, \"inputs\": {", def->name, f.id);
    for (size_t k = 0; k < frames[i].inputs.size(); ++k) {
      std::fprintf(json, "%s\"%s\": %.17g", k ? ", " : "", frames[i].inputs[k].first.c_str(),
                   frames[i].inputs[k].second);
    }
    std::fprintf(json, "}, \"cpp\": {");
    for (uint8_t s = 0; s < def->signal_count; ++s) {
      const hb::SignalDef& sig = def->signals[s];
      std::fprintf(json, "%s\"%s\": %.9g", s ? ", " : "", sig.name,
                   static_cast<double>(hb::RawToPhysical(sig, hb::ExtractRaw(f.data, sig))));
    }
    std::fprintf(json, "}}%s\n", i + 1 < frames.size() ? "," : "");
  }
  std::fprintf(json, "]}\n");
  std::fclose(log);
  std::fclose(json);
  return 0;
}
