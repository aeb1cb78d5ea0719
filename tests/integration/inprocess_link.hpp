// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "halemu/emu/oracle.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"
#include "halemu/fw/controller.hpp"

/// The firmware core driven directly against the plant, in one process, with no bus: the
/// device samples are handed to the core as the platform layer would decode them. Test-only
/// glue (the emulator itself never links the firmware core).
namespace halemu::test {

/// Turns the plant's newest device samples into the core's Inputs: a sample is `fresh` the
/// period its sequence number changes, and its age counts from the time it was taken.
class InProcessLink {
 public:
  /// Inputs for the period starting at t_us.
  fw::Inputs MakeInputs(const emu::PlantMeasurements& meas, uint64_t t_us);
  /// The core's outputs as the six power-unit commands.
  static std::array<emu::PowerUnitCommand, emu::kNumJoints> Commands(const fw::Outputs& out);
  /// What the monitor in front of the patient shows.
  static emu::MonitorDisplay Monitor(const fw::Telemetry& telemetry);
  /// The trace's columns that come from the firmware.
  static emu::ExternalSignals External(const fw::Telemetry& telemetry);

  bool estop = false;            ///< therapist's emergency stop (the next Inputs)
  bool restart_request = false;  ///< manual restart (the next Inputs)

 private:
  std::array<uint32_t, emu::kNumJoints> unit_seq_{};
  std::array<uint32_t, 2> shoe_seq_{};
  uint32_t accel_seq_ = 0;
};

/// A phase change seen in the firmware's telemetry.
struct PhaseChange {
  int phase = 0;
  double t_s = 0.0;
};

/// Everything one in-process run produced.
struct InProcessResult {
  std::vector<emu::TraceRow> rows;
  std::vector<PhaseChange> phases;  ///< starts with the phase at t = 0
  std::vector<emu::Verdict> verdicts;
  std::vector<emu::OracleEvent> events;
  emu::OracleSummary summary;
  uint32_t fault_bits_seen = 0;  ///< OR of the firmware's fault bits over the run
  /// (time, new bits) each time the firmware latched a fault bit it had not shown before
  std::vector<std::pair<double, uint32_t>> fault_onsets;
  bool AllPass() const;
  /// "phase 0 @ 0.000 s, phase 1 @ 3.412 s, ..." and each verdict, for failure messages.
  std::string Describe() const;
};

/// Runs a scenario to its end with the firmware core in the loop.
/// `telemetry`, when given, receives the firmware's telemetry of every period (tuning).
/// The firmware parameters the scenario gives (firmware.params_file + overrides, the same
/// text halemu run hands hal-firmware as firmware.yaml) over the firmware's defaults.
/// Throws std::runtime_error with the firmware's message if they do not validate.
fw::Params ScenarioFirmwareParams(const emu::Scenario& scenario);

InProcessResult RunInProcess(const emu::Scenario& scenario, const std::string& engine,
                             const fw::Params& params,
                             std::vector<fw::Telemetry>* telemetry = nullptr);

}  // namespace halemu::test
