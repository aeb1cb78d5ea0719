// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "halemu/fw/step_context.hpp"

/// Step's supervisor and its reactions: the actuator and motion checks, the reaction the
/// latched faults call for in each phase, and the protective stop that lowers him onto the
/// seat in phases 1 and 3 (docs/safety.md).
namespace halemu::fw::step {

/// Power-unit checks: torque mismatch, over-current, unit disabled, runaway.
void CheckActuators(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d);

/// Motion checks: joint speed, tracking, left/right asymmetry and pot-chain consistency,
/// stuck pots, descent overrun, the start-up self-test.
void CheckMotion(const Params& p, uint32_t dt_us, State* s, Derived* d);

/// The reaction in force: the latched faults' (FaultReaction), or the return to the seat of
/// a rise that did not bring him over his feet (SupervisorState::rise_return).
ReactionPlan PlanReaction(const Params& p, const State& s, const Derived& d);

/// The reactions implied by the latched faults in the current phase.
ReactionPlan FaultReaction(const Params& p, const State& s, const Derived& d);

/// Under a stop that lowers him in the descent, moves the descent plan's clock on, no faster
/// than stop_lowering_speed_mps of hip height.
void AdvanceStopPlan(const Params& p, uint32_t dt_us, State* s);

/// A stop that lowers him during the rise begins: the knees and hips planned back to the
/// posture the rise began from, the shanks held.
void BeginStopLoweringRise(const Params& p, const Derived& d, State* s);

/// The references of a stop lowering him during the rise, one period on.
void UpdateStopLoweringRise(uint32_t dt_us, State* s);

/// Lowering under a stop: the seat reached and carrying him, then the decay to the seated
/// output (no phase transition).
void UpdateStopSettle(const Params& p, const Derived& d, uint32_t dt_us, State* s);

/// The weight of the control law against the seated output while a stop settles him on the
/// seat: 1 before, a raised cosine to 0 over seat_decay_us (as phase 4), 0 once down.
float StopSettleWeight(const Params& p, const SupervisorState& sup);

/// Forgets a stop's lowering (a hold that ended by a manual restart).
void ResetStopLowering(SupervisorState* sup);

}  // namespace halemu::fw::step
