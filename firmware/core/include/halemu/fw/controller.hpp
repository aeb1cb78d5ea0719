// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/model.hpp"
#include "halemu/fw/params.hpp"
#include "halemu/fw/phase.hpp"
#include "halemu/fw/reference.hpp"
#include "halemu/fw/seated_hold.hpp"
#include "halemu/fw/sensing.hpp"
#include "halemu/fw/types.hpp"

/// The controller core's entry points: Init once, then Step once per control period.
/// No I/O, clock, heap, globals, exceptions or RTTI; the caller owns Params and State.
namespace halemu::fw {

/// Per-joint sensor and supervisor state.
struct JointState {
  float angle_rad = 0.0F;          ///< last accepted angle, rad
  bool has_angle = false;          ///< an accepted sample exists and is within its timeout
  uint32_t since_accept_us = 0;    ///< time since the last accepted sample, us
  uint32_t rejected = 0;           ///< consecutive rejected (out-of-range or jumping) samples
  bool last_reject_range = false;  ///< the last rejection was an out-of-range sample
  FrameWindow comm;                ///< frames the platform rejected among the last ones
  FilteredDerivative speed;        ///< filtered angular speed
  Debouncer over_speed;            ///< speed above the limit
  SampleDebouncer torque_mismatch;  ///< measured torque far from the command
  SampleDebouncer overcurrent;     ///< current above its limit
  SampleDebouncer unit_disabled;   ///< unit reports disabled while commanded enabled
  Debouncer tracking;              ///< angle far from the reference (hip, knee)
  /// Stuck-pot window (phases 1 and 3): this pot's and its twin's (the other leg's same
  /// joint) accepted angles when this one last moved by more than pot_stuck_band_rad
  bool still_window = false;
  float still_from_rad = 0.0F;
  float still_twin_from_rad = 0.0F;
};

/// Per-shoe sensor and supervisor state.
struct ShoeState {
  std::array<float, kPadsPerShoe> frf_N{};  ///< last good pad forces, N
  float airbag_kg = 0.0F;                   ///< last good air bag reading, kg
  bool has_sample = false;                  ///< a good sample exists within its timeout
  FrameWindow comm;                         ///< rejected frames among the last ones
  SampleDebouncer range;                    ///< pad out of range (judged per sample)
  Debouncer airbag_mismatch;                ///< FRF sum vs air bag
  float frf_sum_lagged_N = 0.0F;            ///< FRF sum through the air bag's lag, N
  bool frf_sum_lag_primed = false;          ///< frf_sum_lagged_N holds a value
};

/// One power unit's link to the firmware and what it delivers (link_resume.cpp,
/// torque_loss.cpp; docs/safety.md, "Link resume").
struct UnitLinkState {
  /// not under the firmware's control: the unit reports its own command timeout (its
  /// watchdog's timeout_action runs), or it is silent with the link lost
  bool adrift = false;
  float follow_Nm = 0.0F;       ///< the torque it was last measured giving (kt i), N m
  bool resuming = false;        ///< taken back: its command blends into the control law's
  uint32_t resume_us = 0;       ///< time since it was taken back, us
  float resume_from_Nm = 0.0F;  ///< the command when it was taken back, N m
  SampleDebouncer partial_torque;  ///< delivering less than its command (bit 25)
  SampleDebouncer partial_motion;  ///< its joint receiving less than its command (bit 25)
  bool motion_filtered = false;    ///< the two filters below hold a judged sample
  float motion_Nm = 0.0F;          ///< the torque his motion says it delivers, low-passed, N m
  float motion_cmd_Nm = 0.0F;      ///< its command, low-passed the same way, N m
};

/// Supervisor state: latched faults and the detectors that are not per device.
struct SupervisorState {
  uint32_t fault_bits = 0;         ///< latched FaultBit set
  uint8_t joint_fault_mask = 0;    ///< latched joint-specific faults (bit = joint index)
  uint8_t unit_fault_mask = 0;     ///< latched faults of the power unit itself (bit = joint)
  uint8_t joint_off_mask = 0;      ///< joints whose power unit is switched off
  uint8_t shoe_fault_mask = 0;     ///< latched shoe faults (bit = side)
  bool restart_prev = false;       ///< previous restart_request (edge detection)
  bool restart_refused = false;    ///< the last restart request was refused
  FrameWindow accel_comm;          ///< rejected accelerometer frames among the last ones
  SampleDebouncer accel_magnitude;  ///< | |f| - g | too large, or a non-finite sample
  Debouncer trunk_consistency;     ///< accelerometer vs pot trunk angle
  Debouncer frf_total;             ///< FRF sum above the weight
  std::array<Debouncer, 2> asymmetry;  ///< hip, knee left vs right
  Debouncer chain_consistency;         ///< left vs right pot chain (ankle - knee + hip)
  uint32_t since_init_us = 0;      ///< time since Init (self-test window), us
  bool self_test_done = false;     ///< the start-up posture check has been made
  // protective stop in phases 1 and 3: he is lowered onto the seat (docs/safety.md)
  bool stop_lowering = false;      ///< the stop in force lowers him onto the seat
  /// rising: the knees' lowering plan, from where they were at the stop to the seated angle
  /// the rise began from (min-jerk in hip height, as the rise's own plan)
  std::array<KneeTrajectory, kNumSides> stop_knee_plan{};
  std::array<float, kNumSides> stop_hip_from_rad{};  ///< rising: hip at the stop, rad
  std::array<float, kNumSides> stop_ankle_from_rad{};  ///< rising: ankle at the stop, rad
  bool stop_near_seat = false;  ///< rising: stopped within seat_height_margin_m of the seat
  uint32_t stop_time_us = 0;       ///< rising: time along stop_knee_plan, us
  Debouncer stop_seat;             ///< lowering: the seat reached ((6) / (6')), carrying him
  float stop_frf_max_N = 0.0F;     ///< lowering: the most the feet carried since the stop, N
  bool stop_settling = false;      ///< on the seat: the torques decay to the seated output
  uint32_t stop_settle_us = 0;     ///< time since the settling began, us
  bool stop_down = false;          ///< settled on the seat: every unit off, as seated
  /// the rise did not bring him over his feet: he is returned to the seat (no fault)
  bool rise_return = false;
  // the link to the units (issue 21)
  std::array<UnitLinkState, kNumJoints> unit_link{};  ///< per power unit
  // a fault late in the rise: finish it or lower him (rise_fault.hpp)
  bool rise_fault_decided = false;  ///< the rise's first fault has been judged
  bool rise_finish = false;         ///< the stop finishes the rise, then holds him standing
  bool rise_finish_up = false;      ///< the finished rise has brought him up: held
  float finish_share_left = 0.5F;   ///< the left leg's share while one knee is off
  float last_feet_load_N = 0.0F;    ///< the feet's load at the last usable shoe sample, N
  // the link's own faults in the rise (session 11; rise_fault.hpp, "the link's faults")
  uint32_t link_timeout_bits = 0;   ///< node timeouts first seen while the link was lost
  bool estop_pressed = false;       ///< the panel was heard pressed (not merely silent)
  bool rise_fault_waiting = false;  ///< the decision waits for the link to come back
  uint32_t rise_wait_from_us = 0;   ///< time_in_phase_us when the wait began, us
};

/// All mutable controller data (MuJoCo's mjData). Zero-initialise with Init.
struct State {
  bool initialised = false;         ///< Init has run
  ParamCheck params_check{};        ///< result of the last parameter validation
  uint64_t last_t_us = 0;           ///< previous Inputs::t_us
  bool have_last_t = false;         ///< last_t_us is meaningful
  Phase phase = Phase::kSitting;    ///< current phase
  uint32_t time_in_phase_us = 0;    ///< time since the phase began, us
  bool hold = false;                ///< protective stop in force
  std::array<JointState, kNumJoints> joint{};
  std::array<ShoeState, kNumSides> shoe{};
  float accel_pitch_rad = 0.0F;     ///< last good accelerometer pitch, rad
  float accel_norm_mps2 = 9.81F;    ///< its |f|, m/s^2
  bool has_accel = false;           ///< a good accelerometer sample within its timeout
  TrunkFilter trunk{};              ///< fused trunk pitch
  FilteredDerivative cop_speed{};   ///< filtered dx_cop/dt
  std::array<FilteredDerivative, kNumSides> com_speed{};  ///< filtered d(model CoM)/dt per leg
  float load_share_left = 0.5F;     ///< filtered upper-body share of the left leg
  // phase machine
  Debouncer start{};                ///< (1)-(3)
  Debouncer standing{};             ///< (4)
  Debouncer sit{};                  ///< (5)
  Debouncer seat{};                 ///< (6) or (6') with the seat carrying him
  Debouncer seat_near{};            ///< (6) or (6') alone: the seat search begins
  bool seat_search = false;         ///< phase 3: lowering on past the plan to find the seat
  Debouncer seat_search_end{};      ///< the search at its end (or too low), no seat
  float seat_frf_max_N = 0.0F;      ///< the most the feet carried since the search began, N
  Debouncer rearm{};                ///< start conditions false (arming)
  bool armed = false;               ///< a start may be detected
  Debouncer rise_not_arrived{};     ///< rise: not over his feet past the arrival point
  uint32_t rise_lag_held_us = 0;    ///< rise: plan time withheld while he lagged, us
  float stand_cop_mean_m = 0.0F;    ///< standing: the COP where he stands (learnt), m
  float stand_cop_dev_m = 0.0F;     ///< standing: its mean absolute deviation, m
  bool stand_cop_primed = false;    ///< the two hold values
  // references
  /// the seat the descents return to: knee when the first phase 1 after start-up began (later
  /// rises start where a descent put him; controller.md section 4, item 11)
  std::array<float, kNumSides> knee_at_rise_start_rad{};
  float hip_height_at_rise_start_m = 0.0F;  ///< model hip height above the ankles then, m
  std::array<float, kNumSides> hip_at_rise_start_rad{};   ///< hip when this phase 1 began
  std::array<float, kNumSides> ankle_at_rise_start_rad{};  ///< ankle when the first began
  bool rise_seen = false;  ///< a rise began since start-up (its start posture is known)
  std::array<float, kNumSides> ankle_plan_start_rad{};  ///< ankle when phase 3 began
  std::array<float, kNumSides> ankle_plan_end_rad{};    ///< planned ankle at the seat
  std::array<float, kNumSides> ankle_ref_rad{};         ///< descent shank reference (ankle)
  bool descent_lean_done = false;  ///< phase 3: the lean-first stage is over
  std::array<KneeTrajectory, kNumSides> knee_plan{};      ///< trajectory of phase 1 / 3
  uint32_t plan_time_us = 0;  ///< time along knee_plan (phases 1-2 rise, 3-4 descent), us
  std::array<float, kNumSides> knee_ref_rad{};
  std::array<float, kNumSides> knee_ref_speed_rad_s{};
  std::array<float, kNumSides> hip_ref_rad{};
  std::array<bool, kNumSides> hip_ref_saturated{};
  float cop_ref_m = 0.0F;
  float cop_trim_m = 0.0F;          ///< measured-COP trim of the (14) target, m
  float cop_ref_start_m = 0.0F;     ///< phase 1: COP reference at the rise start (measured)
  float cop_ref_speed_mps = 0.0F;   ///< the COP reference's planned rate, m/s
  bool rise_reversing = false;      ///< phase 1: the rise plan runs backwards (return to seat)
  bool rise_seat_off = false;       ///< phase 1: the feet have taken his weight
  Debouncer rise_returned{};        ///< the returned rise back on the seat, the seat carrying him
  float rise_com_start_m = 0.0F;    ///< phase 1: model CoM (13) where he sat when it began, m
  std::array<float, kNumSides> ankle_hold_ref_rad{};  ///< ankle angle held without a COP
  bool ankle_angle_mode = false;    ///< ankle law on the angle (COP lost)
  float decay = 1.0F;               ///< phase-4 torque weight
  std::array<float, kNumSides> knee_integral_Nm{};  ///< standing knee integral term, N m
  // outputs of the previous period
  std::array<float, kNumJoints> last_cmd_Nm{};
  std::array<bool, kNumJoints> last_enable{};
  SupervisorState supervisor{};
  SeatedHoldState seated_hold{};  ///< phase 0's hold of the seated posture
};

/// Initialises `state` for `params` (seated, phase 0, unarmed, no faults). Returns the
/// parameter validation; with an invalid set the core never enables a power unit.
[[nodiscard]] ParamCheck Init(const Params& params, State* state);

/// One control period: sensor processing, supervisor, phase machine, references, control
/// law, limits. `inputs.t_us` must grow by about control_period_us per call.
Outputs Step(const Params& params, const Inputs& inputs, State* state);

}  // namespace halemu::fw
