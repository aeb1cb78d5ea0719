// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "halemu/fw/phase.hpp"
#include "halemu/fw/step_context.hpp"

/// Step's intention estimation and phase entries: the debounced conditions (1)-(6) the
/// phase machine (NextPhase) reads, and what each phase sets up when it begins
/// (docs/controller.md section 2).
namespace halemu::fw::step {

/// The transition conditions of this period, debounced; `start_bits` gets the start
/// conditions for telemetry (1 hip, 2 COP, 4 load, 8 trunk, 16 armed).
PhaseConditions EvaluateConditions(const Params& p, const Derived& d, const ReactionPlan& r,
                                   uint32_t dt_us, State* s, uint8_t* start_bits);

/// Enters phase `next`: resets the debouncers, plans the transfer it begins.
void EnterPhase(const Params& p, Phase next, const Derived& d, State* s);

}  // namespace halemu::fw::step
