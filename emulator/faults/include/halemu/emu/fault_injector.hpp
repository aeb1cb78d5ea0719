// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "halemu/bridge/bus_faults.hpp"
#include "halemu/emu/fault_spec.hpp"
#include "halemu/emu/noise.hpp"
#include "halemu/emu/oracle.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/scenario.hpp"

/// The fault injector (docs/faults.md): the scenario's and the command line's faults, each
/// started by its trigger and applied on the path the firmware reads: device samples before
/// encoding and unit torques (the Plant's DeviceHooks), the frames on the bus (two
/// bridge::BusFaultStage: device frames before the timing model, command frames at the
/// units' receivers), the e-stop panel and the wearer. Deterministic: each fault k draws
/// from its own NoiseSource (run seed, kFaultStreamBase + k).
namespace halemu::emu {

/// Noise stream id of fault k: kFaultStreamBase + k (part of the replay contract).
inline constexpr uint64_t kFaultStreamBase = 101;

/// A fault's life in a run.
struct FaultRecord {
  FaultSpec spec;
  bool started = false;
  uint64_t applied_us = 0;  ///< when it was applied (valid if started)
  bool ended = false;
  uint64_t ended_us = 0;
  int phase_at_onset = -1;  ///< the firmware's phase shown when it was applied (-1 unknown)
  /// Truth at the onset that the expectations depend on.
  std::array<double, kNumJoints> cmd_at_onset_Nm{};
  std::array<bool, kNumJoints> enabled_at_onset{};
  std::array<double, 6> pad_load_at_onset_N{};
};

/// Applies the faults. Build before the run (throws ScenarioError for a fault that cannot be
/// applied), install with Plant::SetDeviceHooks, call Update() once per control period
/// before the period's frames, route the frames through DeviceBus() / CommandBus().
class FaultInjector : public DeviceHooks {
 public:
  /// faults: scenario.faults (with any command-line ones appended); nominal_bitrate_bps: the
  /// bus profile's (bus-off recovery time).
  FaultInjector(const Scenario& scenario, uint64_t seed, uint32_t nominal_bitrate_bps);

  /// World faults (W5: chair missing or moved), applied to the scenario before the Plant is
  /// built. Returns true if it changed anything.
  static bool ApplyWorldFaults(Scenario* scenario);

  /// One control period starting at t_us: starts faults whose trigger holds (truth: true
  /// joint angles; phase: the firmware's phase as shown, -1 unknown), ends those whose
  /// duration is over, switches the bus rules.
  void Update(uint64_t t_us, const PlantTruth& truth, int phase);

  /// Frames the device nodes send (and the e-stop panel, heartbeats): Offer before the
  /// timing model, Release at the start of each period.
  bridge::BusFaultStage& DeviceBus() { return device_bus_; }
  /// The torque command frames as the power units receive them.
  bridge::BusFaultStage& CommandBus() { return command_bus_; }
  /// True while a W3 fault holds the e-stop pressed.
  bool EstopPressed() const;
  const std::vector<FaultRecord>& Records() const { return records_; }
  /// Which bus rules belong to fault k (summary: B8 state changes).
  const std::vector<int>& DeviceRules(int k) const { return rules_[static_cast<size_t>(k)].device; }

  // DeviceHooks
  bool OnCommand(int unit, uint64_t t_us, PowerUnitCommand* command) override;
  bool UnitPowered(int unit, uint64_t t_us) override;
  void OnUnitTorque(int unit, uint64_t t_us, double* joint_torque_Nm) override;
  bool OnPowerUnitSample(int unit, PowerUnitMeasurement* sample) override;
  bool OnShoeSample(int side, ShoeMeasurement* sample) override;
  bool OnAccelSample(AccelMeasurement* sample) override;
  void OnWearerTorque(int joint, uint64_t t_us, double* spasm_Nm) override;
  void OnArmWrench(uint64_t t_us, ArmWrench* arms) override;

 private:
  struct Runtime {
    bool armed = false;
    uint64_t armed_us = 0;
    bool stuck_valid = false;
    uint16_t stuck_counts = 0;
    std::array<double, 3> stuck_accel{};
    double frozen_N = 0.0;  ///< S6 frozen: the pad's reading at the first sample of the fault
    uint64_t last_pass_us = 0;
    bool passed_any = false;
  };
  struct Rules {
    std::vector<int> device;   // indices in device_bus_
    std::vector<int> command;  // indices in command_bus_
  };
  /// Fault k acts on this unit / side now.
  bool Acts(size_t k, FaultTargetKind kind, int index) const;
  bool Active(size_t k) const { return active_[k]; }
  /// Power faults: the devices have no power at t_us / are booting at t_us.
  bool Unpowered(uint64_t t_us) const;
  bool Booting(uint64_t t_us) const;
  void AddBusRules(size_t k);
  void Start(size_t k, uint64_t t_us, const PlantTruth& truth, int phase);
  void SwitchRules(size_t k, bool on, uint64_t t_us);

  Scenario scenario_;
  std::vector<FaultRecord> records_;
  std::vector<Runtime> runtime_;
  std::vector<bool> active_;
  std::vector<NoiseSource> noise_;
  std::vector<Rules> rules_;
  bridge::BusFaultStage device_bus_;
  bridge::BusFaultStage command_bus_;
  uint32_t bitrate_bps_;
  uint64_t now_us_ = 0;
  std::array<bool, kNumJoints> last_enable_{};
  std::array<bool, kNumJoints> needs_enable_edge_{};
  std::array<bool, kNumJoints> was_booting_{};
};

/// What safety.md says the firmware shows for a fault applied in a phase.
struct FaultExpectation {
  uint32_t bits = 0;  ///< any of these counts as "seen"; 0 = no detection required
  double limit_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no stated time
  std::string why;  ///< the safety.md row, or why nothing is required
};

/// The expectation for record `r` in `scenario` (control period from it).
FaultExpectation ExpectedReaction(const FaultRecord& r, const Scenario& scenario,
                                  double total_mass_kg);

/// Watches the firmware's answer to the injected faults and judges it (docs/faults.md,
/// "Verdicts"): detection within the stated time, no fall, within stops, commands within
/// rating, no start while faulted, no automatic resume.
class FaultJudge {
 public:
  FaultJudge(const Scenario& scenario, double total_mass_kg);
  /// Fault bits the firmware sent at t_s (EMCY_CONTROLLER or TELEMETRY_STATE).
  void ObserveFaultBits(double t_s, uint32_t bits);
  /// The torque command frame of leg `side` as the firmware sent it (before any bus fault):
  /// torque_Nm and enable of hip, knee, ankle.
  void ObserveCommand(int side, const std::array<double, 3>& torque_Nm,
                      const std::array<bool, 3>& enable);
  /// One period: the injector's records, the truth, the phase shown (-1 unknown), the
  /// last fault bits shown.
  void Observe(const FaultInjector& injector, const PlantTruth& truth, int phase);
  /// The reaction the firmware states (telemetry REACTION, -1 unknown), before Observe of
  /// the same period: a rise it says goes on (INHIBIT_START) may arrive standing.
  void ObserveReaction(int reaction);
  /// Per fault: when the firmware first showed a new fault bit after it was applied (NaN:
  /// never), and which bits.
  struct Seen {
    double first_seen_s = std::numeric_limits<double>::quiet_NaN();
    uint32_t first_bits = 0;
    double detected_s = std::numeric_limits<double>::quiet_NaN();  ///< an expected bit
  };
  const std::vector<Seen>& SeenBy() const { return seen_; }
  /// The verdicts (oracle's no_fall / joints_within_stops come from the caller's oracle).
  std::vector<Verdict> Verdicts(const FaultInjector& injector, const OracleSummary& oracle,
                                const PassCriteria& pass) const;
  /// What each fault's detection is judged against (set when it was applied).
  const std::vector<FaultExpectation>& Expectations() const { return expectations_; }
  /// The bits shown last.
  uint32_t Bits() const { return bits_; }

 private:
  Scenario scenario_;
  double total_mass_kg_;
  uint32_t bits_ = 0;
  uint32_t bits_before_ = 0;
  std::vector<uint32_t> bits_at_apply_;
  std::vector<Seen> seen_;
  std::vector<FaultExpectation> expectations_;
  double worst_command_ratio_ = 0.0;
  std::array<double, kNumJoints> sent_torque_Nm_{};  // the firmware's last commands
  std::array<bool, kNumJoints> sent_enable_{};
  // resume / start bookkeeping
  bool any_detected_ = false;
  double detected_t_s_ = 0.0;
  int phase_at_detection_ = -1;
  int last_phase_ = -1;
  int reaction_ = -1;       // the reaction stated this period and the one before
  int last_reaction_ = -1;
  int resume_periods_ = 0;
  double false_start_s_ = std::numeric_limits<double>::quiet_NaN();
  bool start_faulted_ = false;  // a start sensor fault applied seated is active or latched
  struct BitsChange {
    double t_s;
    uint32_t bits;
  };
  std::vector<BitsChange> pending_;   // changes since the last Observe()
  std::vector<double> change_times_;  // every change of the bits shown, s
};

}  // namespace halemu::emu
