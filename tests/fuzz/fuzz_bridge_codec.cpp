// SPDX-License-Identifier: MIT
// Fuzz harness: the bridge codec (bridge/protocol) and the candump text format
// (bridge/timing frame.hpp) that can.log is written in.
//
// Input: byte 0 picks the mode, the rest is its material.
//   mode 0  decode any bytes: an identifier (a protocol message's, or any 11-bit one), a
//           length 0..64 and that many payload bytes in a heap buffer of exactly that size
//           (ASan reports any read past it), through CheckFrame and every Unpack function.
//           Property: nothing is read past the length; a frame every Unpack accepts packs
//           back to a payload that decodes to the same message (decode is a fixed point of
//           encode o decode).
//   mode 1  encode any message: every field from the input (floats from raw bits: NaN,
//           infinities, huge values), any unit / side / node index. Property:
//           decode(encode(x)) == x within half a count of the signal's resolution (the
//           DBC's factor, as documented in protocol.hpp) for values inside the range; a
//           clamped value decodes to the range's bound; a non-finite value or a bad index
//           packs nothing (dlc 0); what was packed always decodes (kOk).
//   mode 2  candump text: ParseCandump of any text; what it accepts formats back to text
//           that parses to the same frame.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fuzz_input.hpp"
#include "halemu/bridge/frame.hpp"
#include "halemu/bridge/protocol.hpp"

namespace {

namespace br = halemu::bridge;
using halemu::fuzz::FuzzInput;

// ---- decode(encode(x)) == x ----

// one float field: in range -> within half a count; out of range (clamped) -> the bound
void CheckFloat(const char* what, float x, float y, float lo, float hi, float resolution) {
  if (!std::isfinite(x)) return;  // nothing was packed
  FUZZ_CHECK(std::isfinite(y), "%s: %g decoded as %g", what, static_cast<double>(x),
             static_cast<double>(y));
  const float expected = x < lo ? lo : (x > hi ? hi : x);
  const float tol = 0.5F * resolution * 1.0001F + 1e-6F * std::fabs(expected);
  FUZZ_CHECK(std::fabs(y - expected) <= tol, "%s: %.9g packed, %.9g decoded (resolution %g)",
             what, static_cast<double>(x), static_cast<double>(y),
             static_cast<double>(resolution));
}

bool AllFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// a packed payload must decode; returns false if nothing was packed (and checks why)
bool Packed(br::PackStatus st, const br::Payload& p, bool expect_packed) {
  if (st == br::PackStatus::kNonFinite || st == br::PackStatus::kBadIndex) {
    FUZZ_CHECK(p.dlc == 0, "a failed pack (%s) left dlc %u", br::ToString(st), p.dlc);
    FUZZ_CHECK(!expect_packed || st != br::PackStatus::kNonFinite,
               "finite values refused as non-finite");
    return false;
  }
  FUZZ_CHECK(p.dlc > 0 && p.dlc <= 8, "packed dlc %u", p.dlc);
  const br::DecodeStatus d = br::CheckFrame(p.id, p.data, p.dlc, nullptr);
  FUZZ_CHECK(d == br::DecodeStatus::kOk, "packed 0x%03x does not decode: %s", p.id,
             br::ToString(d));
  return true;
}

void EncodeOne(FuzzInput& in) {
  br::Payload p;
  const int kind = in.Byte() % 12;
  const int index = static_cast<int>(in.Byte()) - 128;  // any sign; mostly valid after %
  const int unit = (in.Byte() & 0x80U) != 0 ? index : ((index % 6) + 6) % 6;
  const int side = (in.Byte() & 0x80U) != 0 ? index : ((index % 2) + 2) % 2;
  const uint8_t counter = in.Byte();
  switch (kind) {
    case 0: {
      br::Sync x;
      x.counter = counter;
      if (!Packed(br::PackSync(x, &p), p, true)) return;
      br::Sync y;
      FUZZ_CHECK(br::UnpackSync(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk, "sync");
      FUZZ_CHECK(y.counter == x.counter, "sync counter %u -> %u", x.counter, y.counter);
      return;
    }
    case 1: {
      br::TorqueCommand x;
      for (float& t : x.torque_Nm) t = in.FloatBits();
      for (bool& e : x.enable) e = (in.Byte() & 1U) != 0;
      x.alive_counter = counter;
      const bool ok_index = side == 0 || side == 1;
      if (!Packed(br::PackTorqueCommand(side, x, &p), p, ok_index && AllFinite(x.torque_Nm, 3))) {
        return;
      }
      FUZZ_CHECK(ok_index, "torque command packed for side %d", side);
      br::TorqueCommand y;
      int s = -1;
      FUZZ_CHECK(br::UnpackTorqueCommand(p.id, p.data, p.dlc, &y, &s) == br::DecodeStatus::kOk,
                 "torque command");
      FUZZ_CHECK(s == side, "side %d -> %d", side, s);
      for (int j = 0; j < 3; ++j) {
        CheckFloat("TORQUE", x.torque_Nm[j], y.torque_Nm[j], -100.0F, 100.0F, 0.01F);
        FUZZ_CHECK(x.enable[j] == y.enable[j], "enable %d", j);
      }
      FUZZ_CHECK(y.alive_counter == (counter & 0x0FU), "counter %u -> %u", counter,
                 y.alive_counter);
      return;
    }
    case 2: {
      br::PowerUnitStatus x;
      x.pot_counts = static_cast<uint16_t>(in.Uint(2));
      x.current_A = in.FloatBits();
      x.torque_estimate_Nm = in.FloatBits();
      x.enabled = (in.Byte() & 1U) != 0;
      x.fault_code = in.Byte();
      x.alive_counter = counter;
      const bool ok_index = unit >= 0 && unit < 6;
      const float f[2] = {x.current_A, x.torque_estimate_Nm};
      if (!Packed(br::PackPowerUnitStatus(unit, x, &p), p, ok_index && AllFinite(f, 2))) return;
      br::PowerUnitStatus y;
      int u = -1;
      FUZZ_CHECK(br::UnpackPowerUnitStatus(p.id, p.data, p.dlc, &y, &u) == br::DecodeStatus::kOk,
                 "power unit status");
      FUZZ_CHECK(u == unit, "unit %d -> %d", unit, u);
      FUZZ_CHECK(y.pot_counts == (x.pot_counts > 4095 ? 4095 : x.pot_counts), "pot %u -> %u",
                 x.pot_counts, y.pot_counts);
      CheckFloat("CURRENT", x.current_A, y.current_A, -327.68F, 327.67F, 0.01F);
      CheckFloat("TORQUE_ESTIMATE", x.torque_estimate_Nm, y.torque_estimate_Nm, -163.84F,
                 163.83F, 0.01F);
      FUZZ_CHECK(y.enabled == x.enabled, "enabled");
      return;
    }
    case 3: {
      br::ShoeFrf x;
      for (float& f : x.frf_N) f = in.FloatBits();
      x.airbag_kg = in.FloatBits();
      x.fault_code = in.Byte();
      x.alive_counter = counter;
      const bool ok_index = side == 0 || side == 1;
      const float f[4] = {x.frf_N[0], x.frf_N[1], x.frf_N[2], x.airbag_kg};
      if (!Packed(br::PackShoeFrf(side, x, &p), p, ok_index && AllFinite(f, 4))) return;
      br::ShoeFrf y;
      int s = -1;
      FUZZ_CHECK(br::UnpackShoeFrf(p.id, p.data, p.dlc, &y, &s) == br::DecodeStatus::kOk, "shoe");
      FUZZ_CHECK(s == side, "side");
      for (int k = 0; k < 3; ++k) CheckFloat("FRF", x.frf_N[k], y.frf_N[k], 0.0F, 1000.0F, 0.5F);
      CheckFloat("AIRBAG", x.airbag_kg, y.airbag_kg, 0.0F, 200.0F, 0.1F);
      return;
    }
    case 4: {
      br::Accelerometer x;
      for (float& f : x.specific_force_mps2) f = in.FloatBits();
      x.fault_code = in.Byte();
      x.alive_counter = counter;
      if (!Packed(br::PackAccelerometer(x, &p), p, AllFinite(x.specific_force_mps2, 3))) return;
      br::Accelerometer y;
      FUZZ_CHECK(br::UnpackAccelerometer(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk,
                 "accel");
      for (int k = 0; k < 3; ++k) {
        CheckFloat("ACCEL", x.specific_force_mps2[k], y.specific_force_mps2[k], -39.2266F,
                   39.2266F, 0.00125F);
      }
      return;
    }
    case 5: {
      br::EstopStatus x;
      x.pressed = (in.Byte() & 1U) != 0;
      x.restart_request = (in.Byte() & 1U) != 0;
      x.alive_counter = counter;
      if (!Packed(br::PackEstop(x, &p), p, true)) return;
      br::EstopStatus y;
      FUZZ_CHECK(br::UnpackEstop(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk, "estop");
      FUZZ_CHECK(y.pressed == x.pressed && y.restart_request == x.restart_request, "buttons");
      return;
    }
    case 6: {
      br::NodeEmergency x;
      x.fault_active = (in.Byte() & 1U) != 0;
      x.fault_code = in.Byte();
      x.alive_counter = counter;
      const auto node = static_cast<br::Node>(static_cast<uint8_t>(index) % 16U);
      const bool ok_node = node >= br::Node::kPuHipL && node <= br::Node::kEstop;
      if (!Packed(br::PackNodeEmergency(node, x, &p), p, ok_node)) return;
      br::NodeEmergency y;
      br::Node n = br::Node::kController;
      FUZZ_CHECK(br::UnpackNodeEmergency(p.id, p.data, p.dlc, &y, &n) == br::DecodeStatus::kOk,
                 "node emergency");
      FUZZ_CHECK(n == node && y.fault_active == x.fault_active && y.fault_code == x.fault_code,
                 "node emergency fields");
      return;
    }
    case 7: {
      br::ControllerEmergency x;
      x.fault_bits = static_cast<uint32_t>(in.Uint(4));
      x.alive_counter = counter;
      if (!Packed(br::PackControllerEmergency(x, &p), p, true)) return;
      br::ControllerEmergency y;
      FUZZ_CHECK(br::UnpackControllerEmergency(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk,
                 "controller emergency");
      FUZZ_CHECK(y.fault_bits == x.fault_bits, "fault bits 0x%08x -> 0x%08x", x.fault_bits,
                 y.fault_bits);
      return;
    }
    case 8: {
      br::Heartbeat x;
      x.state = static_cast<br::NodeState>(in.Byte() % 5U);
      x.alive_counter = counter;
      const auto node = static_cast<br::Node>(static_cast<uint8_t>(index) % 16U);
      const bool ok_node = node <= br::Node::kEstop;
      if (!Packed(br::PackHeartbeat(node, x, &p), p, ok_node)) return;
      br::Heartbeat y;
      br::Node n = br::Node::kMonitor;
      FUZZ_CHECK(br::UnpackHeartbeat(p.id, p.data, p.dlc, &y, &n) == br::DecodeStatus::kOk,
                 "heartbeat");
      FUZZ_CHECK(n == node && y.state == x.state, "heartbeat fields");
      return;
    }
    case 9: {
      br::TelemetryState x;
      x.phase = in.Byte() % 16U;
      x.reaction = in.Byte() % 16U;
      x.fault_bits = static_cast<uint32_t>(in.Uint(4));
      x.cop_x_m = in.FloatBits();
      x.cop_pct = in.FloatBits();
      const float f[2] = {x.cop_x_m, x.cop_pct};
      if (!Packed(br::PackTelemetryState(x, &p), p, AllFinite(f, 2))) return;
      br::TelemetryState y;
      FUZZ_CHECK(br::UnpackTelemetryState(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk,
                 "telemetry state");
      FUZZ_CHECK(y.phase == x.phase && y.reaction == x.reaction && y.fault_bits == x.fault_bits,
                 "telemetry state fields");
      CheckFloat("COP_X", x.cop_x_m, y.cop_x_m, -1.024F, 1.0235F, 0.0005F);
      CheckFloat("COP_PCT", x.cop_pct, y.cop_pct, -204.8F, 204.7F, 0.1F);
      return;
    }
    case 10: {
      br::TelemetryJointsLeft x;
      for (float& a : x.joint_angle_rad) a = in.FloatBits();
      x.trunk_angle_rad = in.FloatBits();
      const float f[4] = {x.joint_angle_rad[0], x.joint_angle_rad[1], x.joint_angle_rad[2],
                          x.trunk_angle_rad};
      if (!Packed(br::PackTelemetryJointsLeft(x, &p), p, AllFinite(f, 4))) return;
      br::TelemetryJointsLeft y;
      FUZZ_CHECK(br::UnpackTelemetryJointsLeft(p.id, p.data, p.dlc, &y) == br::DecodeStatus::kOk,
                 "telemetry joints left");
      for (int k = 0; k < 3; ++k) {
        CheckFloat("JOINT", x.joint_angle_rad[k], y.joint_angle_rad[k], -32.768F, 32.767F,
                   0.001F);
      }
      CheckFloat("TRUNK", x.trunk_angle_rad, y.trunk_angle_rad, -32.768F, 32.767F, 0.001F);
      return;
    }
    default: {
      br::TelemetryJointsRight x;
      for (float& a : x.joint_angle_rad) a = in.FloatBits();
      x.cop_ref_x_m = in.FloatBits();
      const float f[4] = {x.joint_angle_rad[0], x.joint_angle_rad[1], x.joint_angle_rad[2],
                          x.cop_ref_x_m};
      if (!Packed(br::PackTelemetryJointsRight(x, &p), p, AllFinite(f, 4))) return;
      br::TelemetryJointsRight y;
      FUZZ_CHECK(br::UnpackTelemetryJointsRight(p.id, p.data, p.dlc, &y) ==
                     br::DecodeStatus::kOk,
                 "telemetry joints right");
      for (int k = 0; k < 3; ++k) {
        CheckFloat("JOINT", x.joint_angle_rad[k], y.joint_angle_rad[k], -32.768F, 32.767F,
                   0.001F);
      }
      CheckFloat("COP_REF", x.cop_ref_x_m, y.cop_ref_x_m, -3.2768F, 3.2767F, 0.0001F);
      return;
    }
  }
}

// ---- decode of any bytes ----

// decode -> encode -> decode gives the same message (for the accepted frames)
template <typename Msg, typename Pack, typename Unpack, typename Same>
void FixedPoint(const char* what, const Msg& m, Pack pack, Unpack unpack, Same same) {
  br::Payload p;
  const br::PackStatus st = pack(m, &p);
  FUZZ_CHECK(st == br::PackStatus::kOk, "%s: a decoded message packs with %s", what,
             br::ToString(st));
  Msg again;
  FUZZ_CHECK(unpack(p, &again) == br::DecodeStatus::kOk, "%s: re-packed does not decode", what);
  FUZZ_CHECK(same(m, again), "%s: decode(encode(decode(bytes))) differs", what);
}

void DecodeOne(FuzzInput& in) {
  uint32_t id = 0;
  const uint8_t pick = in.Byte();
  const auto raw_id = static_cast<uint32_t>(in.Uint(2));
  id = pick < 224 ? br::kMessages[pick % br::kMessageCount].id : raw_id & 0x7FFU;
  const size_t dlc = in.Byte() % 65U;
  // exactly dlc bytes on the heap: a read past them is an ASan report
  std::unique_ptr<uint8_t[]> buf(new uint8_t[dlc > 0 ? dlc : 1]());
  uint8_t* data = dlc > 0 ? buf.get() : nullptr;
  in.Bytes(buf.get(), dlc);
  const auto len = static_cast<uint8_t>(dlc);

  const br::MessageDef* def = nullptr;
  (void)br::CheckFrame(id, data, len, &def);
  br::CounterTracker tracker;
  br::CounterTracker sync_tracker{1, 0, false};

  br::Sync sync;
  (void)br::UnpackSync(id, data, len, &sync, &sync_tracker);
  br::TorqueCommand cmd;
  int index = 0;
  if (br::UnpackTorqueCommand(id, data, len, &cmd, &index) == br::DecodeStatus::kOk) {
    FixedPoint(
        "torque command", cmd,
        [&](const br::TorqueCommand& m, br::Payload* p) {
          return br::PackTorqueCommand(index, m, p);
        },
        [](const br::Payload& p, br::TorqueCommand* m) {
          return br::UnpackTorqueCommand(p.id, p.data, p.dlc, m, nullptr);
        },
        [](const br::TorqueCommand& a, const br::TorqueCommand& b) {
          for (int j = 0; j < 3; ++j) {
            if (a.torque_Nm[j] != b.torque_Nm[j] || a.enable[j] != b.enable[j]) return false;
          }
          return a.alive_counter == b.alive_counter;
        });
  }
  br::PowerUnitStatus pu;
  if (br::UnpackPowerUnitStatus(id, data, len, &pu, &index, &tracker) == br::DecodeStatus::kOk) {
    FixedPoint(
        "power unit status", pu,
        [&](const br::PowerUnitStatus& m, br::Payload* p) {
          return br::PackPowerUnitStatus(index, m, p);
        },
        [](const br::Payload& p, br::PowerUnitStatus* m) {
          return br::UnpackPowerUnitStatus(p.id, p.data, p.dlc, m, nullptr);
        },
        [](const br::PowerUnitStatus& a, const br::PowerUnitStatus& b) {
          return a.pot_counts == b.pot_counts && a.current_A == b.current_A &&
                 a.torque_estimate_Nm == b.torque_estimate_Nm && a.enabled == b.enabled &&
                 a.fault_code == b.fault_code && a.alive_counter == b.alive_counter;
        });
  }
  br::ShoeFrf shoe;
  if (br::UnpackShoeFrf(id, data, len, &shoe, &index) == br::DecodeStatus::kOk) {
    FixedPoint(
        "shoe", shoe,
        [&](const br::ShoeFrf& m, br::Payload* p) { return br::PackShoeFrf(index, m, p); },
        [](const br::Payload& p, br::ShoeFrf* m) {
          return br::UnpackShoeFrf(p.id, p.data, p.dlc, m, nullptr);
        },
        [](const br::ShoeFrf& a, const br::ShoeFrf& b) {
          for (int k = 0; k < 3; ++k) {
            if (a.frf_N[k] != b.frf_N[k]) return false;
          }
          return a.airbag_kg == b.airbag_kg && a.fault_code == b.fault_code;
        });
  }
  br::Accelerometer acc;
  if (br::UnpackAccelerometer(id, data, len, &acc) == br::DecodeStatus::kOk) {
    FixedPoint(
        "accelerometer", acc,
        [](const br::Accelerometer& m, br::Payload* p) { return br::PackAccelerometer(m, p); },
        [](const br::Payload& p, br::Accelerometer* m) {
          return br::UnpackAccelerometer(p.id, p.data, p.dlc, m);
        },
        [](const br::Accelerometer& a, const br::Accelerometer& b) {
          for (int k = 0; k < 3; ++k) {
            if (a.specific_force_mps2[k] != b.specific_force_mps2[k]) return false;
          }
          return a.fault_code == b.fault_code;
        });
  }
  br::EstopStatus estop;
  (void)br::UnpackEstop(id, data, len, &estop, &tracker);
  br::NodeEmergency emcy;
  br::Node node = br::Node::kController;
  (void)br::UnpackNodeEmergency(id, data, len, &emcy, &node);
  br::ControllerEmergency cemcy;
  (void)br::UnpackControllerEmergency(id, data, len, &cemcy);
  br::Heartbeat hb;
  (void)br::UnpackHeartbeat(id, data, len, &hb, &node, &tracker);
  br::TelemetryState ts;
  if (br::UnpackTelemetryState(id, data, len, &ts) == br::DecodeStatus::kOk) {
    FixedPoint(
        "telemetry state", ts,
        [](const br::TelemetryState& m, br::Payload* p) { return br::PackTelemetryState(m, p); },
        [](const br::Payload& p, br::TelemetryState* m) {
          return br::UnpackTelemetryState(p.id, p.data, p.dlc, m);
        },
        [](const br::TelemetryState& a, const br::TelemetryState& b) {
          return a.phase == b.phase && a.reaction == b.reaction && a.fault_bits == b.fault_bits &&
                 a.cop_x_m == b.cop_x_m && a.cop_pct == b.cop_pct;
        });
  }
  br::TelemetryJointsLeft tl;
  (void)br::UnpackTelemetryJointsLeft(id, data, len, &tl);
  br::TelemetryJointsRight tr;
  (void)br::UnpackTelemetryJointsRight(id, data, len, &tr);
  br::TelemetryJointRefs refs;
  if (br::UnpackTelemetryJointRefs(id, data, len, &refs) == br::DecodeStatus::kOk) {
    FixedPoint(
        "telemetry joint refs", refs,
        [](const br::TelemetryJointRefs& m, br::Payload* p) {
          return br::PackTelemetryJointRefs(m, p);
        },
        [](const br::Payload& p, br::TelemetryJointRefs* m) {
          return br::UnpackTelemetryJointRefs(p.id, p.data, p.dlc, m);
        },
        [](const br::TelemetryJointRefs& a, const br::TelemetryJointRefs& b) {
          // an ankle without a reference is NaN on both sides
          for (int i = 0; i < 6; ++i) {
            const bool none = i % 3 == 2 && !a.ankle_valid[i / 3];
            if (none ? !std::isnan(b.ref_rad[i]) : a.ref_rad[i] != b.ref_rad[i]) return false;
          }
          return a.ankle_valid[0] == b.ankle_valid[0] && a.ankle_valid[1] == b.ankle_valid[1];
        });
  }
}

// ---- candump text ----

bool SameFrame(const br::Frame& a, const br::Frame& b) {
  if (a.id != b.id || a.flags != b.flags || a.len != b.len) return false;
  for (int i = 0; i < a.len && i < br::kFdMaxLen; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

void CandumpOne(FuzzInput& in) {
  std::string text;
  while (in.More() && text.size() < 512) text += static_cast<char>(in.Byte());
  br::Frame f;
  std::string error;
  if (!br::ParseCandump(text, &f, &error)) {
    FUZZ_CHECK(!error.empty(), "rejected without a message");
    return;
  }
  FUZZ_CHECK(f.len <= br::kFdMaxLen, "parsed length %u", f.len);
  const std::string again = br::FormatCandump(f);
  br::Frame g;
  FUZZ_CHECK(br::ParseCandump(again, &g, &error), "'%s' does not parse back: %s", again.c_str(),
             error.c_str());
  FUZZ_CHECK(SameFrame(f, g), "'%s' parses to another frame", again.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzInput in(data, size);
  switch (in.Byte() % 3) {
    case 0:
      while (in.More()) DecodeOne(in);
      break;
    case 1:
      while (in.More()) EncodeOne(in);
      break;
    default:
      CandumpOne(in);
      break;
  }
  return 0;
}
