// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/step_context.hpp"

/// A fault late in the rise: finish it or lower him (issue 21; docs/safety.md, "Finish or
/// lower"). Past seat-off, with his CoM over his feet, the stop's lowering takes him back
/// across the whole height he has gained with the units that are left, and lands him on the
/// chair at 0.6 m/s; the rise's own plan, run on by the units that still work (the other
/// knee carrying the lost knee's share, the hips, the ankles), ends with him standing, held.
/// Decided once, from his state when the first fault latches; abandoned for the lowering if
/// a fault follows that finishing cannot ride (a sensor, more than one knee, a hip, an ankle).
namespace halemu::fw::step {

/// The fault bits a finishing rise can ride: a unit's own faults (the unit switched off or
/// weak), the link lost and back, and what a dead knee itself makes the supervisor see
/// (tracking, asymmetry, a late transfer), with the start-only faults.
uint32_t RiseFinishBits();

/// Notes, before the faults latch this period, the node timeouts (units, shoes,
/// accelerometer, a silent E-stop panel) first seen while the link is lost (bit 24 or a unit
/// adrift): the link's, not those nodes' own. A panel heard pressed is never the link's.
void NoteLinkFaults(const Inputs& in, const Derived& d, State* s);

/// The latched faults are only the link's: bit 24 and the node timeouts NoteLinkFaults
/// gave it (start-only faults aside).
bool LinkFaultsOnly(const SupervisorState& sup);

/// How far up the rise has brought him: the model hip height (HipHeight) from its height at
/// the rise's start (0) to straight legs, shank + thigh (1), clamped to [0, 1].
float RiseHeightFraction(const Params& p, const Derived& d, const State& s);

/// He is over his feet: the feet carry at least rise_finish_min_frf_N_per_kg of
/// total_mass_kg, the measured COP and the model CoM (13) both at least
/// rise_finish_margin_m inside the heel and toe pads. With the shoes unusable, no finish.
bool OverHisFeet(const Params& p, const Derived& d, const State& s);

/// The units the stop switches off (FaultReaction's joint_off_mask) leave a finishing rise
/// its work: at most one knee, no hip, no ankle, every pot read.
bool FinishCapable(const Derived& d, uint8_t off_mask);

/// Latches the decision in phase 1 when the first fault latches (rise_fault_finish on);
/// with rise_fault_wait_link, faults only the link's wait for it to be back (no unit
/// adrift) up to rise_fault_link_wait_max_us, held meanwhile:
/// finish when he is over his feet and the fault is one finishing can ride; abandons it for
/// the lowering when a later fault is not; forgets it when the faults are cleared. Before
/// PlanReaction.
void DecideRiseFault(const Params& p, const Derived& d, State* s);

/// The stop FaultReaction planned for the rise, under a finishing decision: the rise goes
/// on along its plan (no hold, INHIBIT_START on the bus: the transfer continues, nothing
/// starts after it) to standing (phase 2, where the fault holds him, HOLD). With the knee
/// that is off not straight enough for the standing condition (4), once the plan's time has
/// run and a second more, it holds him in phase 1 (HOLD). A restart takes him down, as after
/// any stop on his feet.
void ApplyRiseFinish(const State& s, ReactionPlan* r);

/// While a finishing rise (and the hold after it) has one knee off, the other leg's model
/// carries rise_finish_leg_share of the upper body (the law's gravity terms of that leg),
/// reached from the share in force along load_share_time_constant_s. After LoadShare.
void ShareOffKnee(const Params& p, uint32_t dt_us, State* s);

/// While a finishing rise (and the hold after it) has one knee off, that leg's ankle leaves
/// the CoM law (7), whose model CoM runs through the free knee (a 25 Hz limit cycle of that
/// ankle tripped its runaway check, bit 5, at the end of the rise), for a share of the two
/// ankles' torque in the ratio of the feet's loads (the other ankle takes the rest) and a
/// soft position loop on the other ankle's angle (ankle_hold gains): the shanks stay
/// parallel, the loaded foot balances him. After ControlLaw.
void FinishAnkles(const Params& p, const Derived& d, const State& s,
                  std::array<float, kNumJoints>* tau);

/// The knee angle the standing condition (4) judges: `both_max_rad` (the larger of the two
/// knees), or while a finishing rise has one knee off, the other knee's (the free knee is
/// not straightened by a unit; he stands on the other).
float StandingKneeRad(const Derived& d, const State& s, float both_max_rad);

}  // namespace halemu::fw::step
