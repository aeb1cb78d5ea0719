// SPDX-License-Identifier: MIT
// Fuzz harness: the firmware's CAN receive path (firmware/platform InputCollector) and the
// core behind it. The input is a script of periods and frames (any identifier, any flags:
// classic, FD, extended, remote, error; any length byte 0..255, any payload); every period
// is closed with Fill + fw::Step as hal-firmware does.
//
// Input format (make_can_seeds.py writes it from a real can.log):
//   byte 0            options: bit 0 = no e-stop panel (estop_timeout_us 0)
//   then records      op = byte % 3:
//     0 frame         flags (1), id (4, little endian), len (1), min(len, 64) data bytes,
//                     arrival delay in the period (1, x 4 us)
//     1 SYNC          counter (1), periods advanced - 1 (1, mod 8): opens the period
//     2 end           Fill at the period's time, Step, EndPeriod (as the period loop)
//
// Properties (docs/firmware-process.md "From frames to the core's inputs", docs/safety.md):
//   - never a crash, over-read or undefined behaviour (ASan + UBSan);
//   - what reaches the core is inside the protocol's ranges (DBC min/max): pot counts
//     0..4095, current +-327.68 A, pads 0..1000 N, air bag 0..200 kg, accelerometer +-4 g,
//     all finite;
//   - a node never heard is never fresh; a silent panel past its timeout reads as pressed;
//   - the core's commands are finite and within torque_limit_Nm; "all off" disables every
//     unit; a latched fault bit stays latched until a restart request.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "halemu/fw/controller.hpp"
#include "halemu/fw/params.hpp"
#include "halemu/fw/platform/input_collector.hpp"

namespace {

namespace br = halemu::bridge;
namespace fw = halemu::fw;
using halemu::fuzz::FuzzInput;

constexpr uint64_t kPeriodUs = 1000;

bool Within(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }

void CheckInputs(const fw::Inputs& in, const fw::InputCollector& c, uint64_t t_us,
                 uint64_t first_t_us, uint32_t estop_timeout_us) {
  for (int j = 0; j < fw::kNumJoints; ++j) {
    const fw::PowerUnitInput& u = in.power_unit[j];
    FUZZ_CHECK(u.pot_counts <= 4095, "unit %d pot %u", j, u.pot_counts);
    FUZZ_CHECK(Within(u.current_A, -327.69F, 327.68F), "unit %d current %g", j,
               static_cast<double>(u.current_A));
    FUZZ_CHECK(!u.fresh || c.PowerUnit(j).has_sample, "unit %d fresh without a sample", j);
  }
  for (int s = 0; s < fw::kNumSides; ++s) {
    const fw::ShoeInput& sh = in.shoe[s];
    for (int p = 0; p < fw::kPadsPerShoe; ++p) {
      FUZZ_CHECK(Within(sh.frf_N[p], 0.0F, 1000.0F), "shoe %d pad %d %g", s, p,
                 static_cast<double>(sh.frf_N[p]));
    }
    FUZZ_CHECK(Within(sh.airbag_kg, 0.0F, 200.0F), "shoe %d air bag %g", s,
               static_cast<double>(sh.airbag_kg));
    FUZZ_CHECK(!sh.fresh || c.Shoe(s).has_sample, "shoe %d fresh without a sample", s);
  }
  for (int k = 0; k < 3; ++k) {
    FUZZ_CHECK(Within(in.accel.specific_force_mps2[k], -39.23F, 39.23F), "accel %d %g", k,
               static_cast<double>(in.accel.specific_force_mps2[k]));
  }
  FUZZ_CHECK(!in.accel.fresh || c.Accel().has_sample, "accel fresh without a sample");
  // a lost safety input reads as pressed
  const uint64_t since = c.Estop().has_sample ? c.Estop().sample_t_us : first_t_us;
  if (estop_timeout_us > 0 && t_us > since && t_us - since > estop_timeout_us) {
    FUZZ_CHECK(in.estop, "panel silent %llu us but estop false",
               static_cast<unsigned long long>(t_us - since));
    FUZZ_CHECK(!in.restart_request, "a silent panel requested a restart");
  }
}

void CheckOutputs(const fw::Params& params, const fw::Inputs& in, const fw::Outputs& out,
                  uint32_t faults_before) {
  for (int j = 0; j < fw::kNumJoints; ++j) {
    const float cmd = out.torque_cmd_Nm[j];
    FUZZ_CHECK(std::isfinite(cmd), "unit %d command not finite", j);
    FUZZ_CHECK(std::fabs(cmd) <= params.torque_limit_Nm[j] + 1e-3F,
               "unit %d command %g beyond its limit %g", j, static_cast<double>(cmd),
               static_cast<double>(params.torque_limit_Nm[j]));
    if (out.telemetry.reaction == fw::Reaction::kTorqueOff) {
      FUZZ_CHECK(!out.enable[j], "unit %d enabled under torque-off", j);
    }
  }
  if (!in.restart_request) {
    FUZZ_CHECK((out.telemetry.fault_bits & faults_before) == faults_before,
               "latched faults 0x%08x dropped to 0x%08x without a restart", faults_before,
               out.telemetry.fault_bits);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzInput input(data, size);
  fw::CollectorOptions options;
  options.estop_timeout_us = (input.Byte() & 1U) != 0 ? 0 : 50000;
  fw::InputCollector collector(options);
  const fw::Params params = fw::DefaultParams();
  static fw::State state;  // large: not on the stack; re-initialised for every input
  state = fw::State{};
  (void)fw::Init(params, &state);

  uint64_t t_us = 0;          // the open period's start
  uint64_t first_t_us = 0;    // the first period's
  bool started = false;
  bool open = false;
  uint32_t faults = 0;
  int steps = 0;
  while (input.More() && steps < 4000) {
    switch (input.Byte() % 3) {
      case 0: {
        // one frame, as a transport could hand it over (or could not: any length byte)
        br::Frame f;
        f.flags = input.Byte();
        f.id = static_cast<uint32_t>(input.Uint(4));
        f.len = input.Byte();
        input.Bytes(f.data, f.len < br::kFdMaxLen ? f.len : br::kFdMaxLen);
        const uint64_t arrival = t_us + 4ULL * input.Byte();
        f.t_us = arrival;
        const fw::FrameResult r = collector.OnFrame(f, arrival);
        FUZZ_CHECK(!r.accepted || r.status == br::DecodeStatus::kOk, "accepted a rejected frame");
        break;
      }
      case 1: {
        const uint8_t counter = input.Byte();
        t_us += kPeriodUs * (1U + input.Byte() % 8U);
        if (!started) first_t_us = t_us;
        started = true;
        collector.BeginPeriod(t_us, counter);
        open = true;
        break;
      }
      default: {
        if (!open) break;
        // the period closes: the core sees its inputs and commands
        fw::Inputs in;
        collector.Fill(t_us, &in);
        CheckInputs(in, collector, t_us, first_t_us, options.estop_timeout_us);
        const fw::Outputs out = fw::Step(params, in, &state);
        CheckOutputs(params, in, out, faults);
        faults = out.telemetry.fault_bits;
        collector.EndPeriod();
        open = false;
        ++steps;
        break;
      }
    }
  }
  return 0;
}
