// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/accelerometer.hpp"
#include "halemu/emu/fault_spec.hpp"
#include "halemu/emu/hand_grip.hpp"
#include "halemu/emu/hoist.hpp"
#include "halemu/emu/passive_legs.hpp"
#include "halemu/emu/patient.hpp"
#include "halemu/emu/physics_backend.hpp"
#include "halemu/emu/power_unit.hpp"
#include "halemu/emu/shoe.hpp"

/// A scenario (worlds/*.yaml): everything one run needs, parsed strictly. The format is
/// documented key by key in docs/scenarios.md. Degrees in the file, radians here.
namespace halemu::emu {

/// Bad scenario input: the message names the file, the line and column, the key and what is
/// allowed ("worlds/x.yaml:12:5: wearer.mass_kg: 500 out of range [30, 150] kg").
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The wearer (the body model is generated from height and mass unless a URDF is given).
struct WearerSpec {
  /// Which body runs (`wearer.body`): the planar sagittal body (default) or the 3-D wearer of
  /// issue 18 (halemu/emu/body3d.hpp; docs/model.md, "The 3-D body"), behind this switch.
  enum class Body { kPlanar, k3d };
  Body body = Body::kPlanar;
  double height_m = 1.60;    ///< 1.2 .. 2.2
  double mass_kg = 68.0;     ///< without the suit, 30 .. 150
  /// The 3-D body only: per side (left 0, right 1) a factor on the leg segments' masses
  /// (`wearer.leg_mass_scale: {left, right}`), 0.5 .. 2 (an asymmetric wearer)
  std::array<double, 2> leg_mass_scale{1.0, 1.0};
  std::string urdf_path;     ///< optional: a body URDF file instead (absolute path after load)
  PassiveLegParams passive;  ///< end stops replaced by the body model's joint limits
  std::vector<SpasmBurst> spasms;
  RandomSpasmParams random_spasms;
};

/// The suit's passive spring and its six power units (index side * 3 + joint).
struct SuitSpec {
  KneeSpringParams knee_spring;
  std::array<PowerUnitParams, kNumJoints> power_units{};
};

/// The chair: a seat block (no backrest) whose top is at height_m.
struct ChairSpec {
  bool present = true;
  double height_m = 0.45;         ///< seat top above the floor, 0.30 .. 0.70
  /// Seat front edge, world x (ankle axis at 0), -0.5 .. 0.3. At -0.08 the knees clear the
  /// edge when he stands in front of the chair (at -0.03 the knee colliders touched it).
  double front_edge_x_m = -0.08;
  double depth_m = 0.44;          ///< 0.2 .. 0.8
  double width_m = 0.50;          ///< 0.2 .. 1.0
};

/// Initial posture.
struct StartSpec {
  enum class Posture { kSeated, kStanding };
  Posture posture = Posture::kSeated;
  double knee_rad = 1.5707963267948966;  ///< seated knee angle (ankle/hip solved to the seat)
  double trunk_rad = 0.0;                ///< trunk pitch at start, forward positive
  double settle_s = 0.0;                 ///< passive settling before t = 0 (motors off), 0 .. 5 s
  /// During the settle the suit's six joints are held at the built posture (the wearer as
  /// the therapist placed him, docs/patient.md "The seated start"): a joint PD with the
  /// knee spring fed forward; released at t = 0 to the units' power-on (off) state. Off:
  /// the joints are free but for the units' back-drive resistance during the settle.
  bool settle_hold = false;
  /// With settle_hold: after t = 0 the hold fades out linearly over this long, s (the
  /// therapist's hands let go as the suit's firmware takes over: its first knee torque is
  /// slewed in over ~50 ms), 0 .. 2 s.
  double settle_release_s = 0.3;
};

/// Device timing and sensor parameters beyond the power units (in SuitSpec).
struct DevicesSpec {
  std::array<ShoeParams, 2> shoes{};
  AccelParams accelerometer;
};

/// Firmware settings: opaque here (the firmware validates them).
struct FirmwareSpec {
  std::string params_file;  ///< absolute path after load, empty = the firmware's defaults
  /// key -> scalar text as written, with the line it came from
  std::map<std::string, std::string> overrides;
  std::map<std::string, int> override_lines;
};

/// Pass criteria: each present one becomes a verdict.
struct PassCriteria {
  std::optional<double> standing_reached_by_s;  ///< truth says standing by then, s
  std::optional<bool> seated_at_end;
  std::optional<bool> no_fall;  ///< no uncontrolled descent
  std::optional<bool> hoist_never_loaded;
  std::optional<bool> joints_within_stops;
  std::optional<bool> no_other_contact;     ///< only feet and buttocks touch anything
  std::optional<bool> com_supported;        ///< COM over the support (or bars holding him)
  std::optional<bool> no_transfer_started;  ///< never left the seat, no phase 1 or 3 shown
  std::optional<std::array<double, 2>> cop_pct_within;  ///< standing: true COP % range
  std::optional<double> max_seat_force_N;               ///< peak seat force (a hard landing)
  /// The reaction stated on the bus is what the suit does (unset: judged in fault runs).
  std::optional<bool> reaction_performed;
};

/// Oracle thresholds.
struct OracleSpec {
  double fast_descent_mps = 0.5;          ///< pelvis falling faster than this: fall
  double descent_without_sit_mps = 0.15;  ///< falling faster with no sit phase shown: fall
  double stop_tolerance_rad = 0.035;      ///< past an anatomical stop by more: violation
  double seat_contact_N = 50.0;           ///< seated when the seat carries more
  double hoist_loaded_N = 5.0;            ///< hoist loaded above this tension
  double bar_support_N = 100.0;           ///< arms "holding him" above this total force
  double standing_knee_rad = 0.175;       ///< standing when both knees below (10 deg) ...
  double standing_hip_rad = 0.35;         ///< ... and both hips below (20 deg), seat unloaded
  double seated_knee_rad = 1.05;          ///< seated at end: knees above (60 deg) and seat loaded
  /// The 3-D body only: pelvis roll beyond this (either way, 20 deg) is a fall to the side
  double side_fall_roll_rad = 0.3490658503988659;
};

/// A parsed scenario.
struct Scenario {
  std::string name;
  std::string description;
  std::string source;        ///< file it came from ("<string>" for ParseScenario without a name)
  double duration_s = 30.0;  ///< 0.01 .. 86400 (24 h: soak runs)
  uint64_t seed = 1;
  uint64_t control_period_us = 1000;  ///< 100 .. 20000 us
  uint64_t physics_step_us = 1000;    ///< divides the control period, 50 .. 5000 us
  WearerSpec wearer;
  SuitSpec suit;
  ChairSpec chair;
  ContactParams foot_floor;
  ContactParams body_chair{5e4, 2e3, 0.6};
  StartSpec start;
  DevicesSpec devices;
  PatientParams patient;
  BarsSpec bars;  ///< the front bar and the 3-D hands' grip schedule (hand_grip.hpp)
  HoistParams hoist;
  FirmwareSpec firmware;
  std::vector<FaultSpec> faults;  ///< faults to inject (docs/faults.md), checked applicable
  PassCriteria pass;
  OracleSpec oracle;
};

/// Parses a scenario file. Throws ScenarioError (file, line, key, allowed range) on any
/// unknown key, wrong type, out-of-range value, or a fault the emulator cannot apply.
Scenario LoadScenario(const std::string& path);

/// Parses scenario text; source_name is used in messages and to resolve relative paths
/// (relative to its directory).
Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name);

/// Parses one `halemu run --fault` argument ("id=S2,target=knee_l,at_s=2,offset_deg=15"),
/// with the checks of a scenario's faults entry; messages start with source_name.
FaultSpec ParseFaultArgument(const std::string& text, const std::string& source_name);

/// Throws ScenarioError when fault `f` cannot be applied in scenario `sc` (e.g. a chair
/// fault with a seated start, a configuration fault after power-on).
void CheckFaultApplicable(const Scenario& sc, const FaultSpec& f);

/// Names used in files: joint names hip/knee/ankle, unit names hip_l .. ankle_r.
const char* JointName(int joint);
/// "hip_l" for index 0 ... "ankle_r" for 5.
std::string UnitName(int index);

}  // namespace halemu::emu
