// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "halemu/fw/step_context.hpp"

/// Step's sensor stage: each period's pots, shoes and accelerometer into `Derived`, with the
/// per-device checks that belong to reading them (docs/controller.md section 1, docs/safety.md).
namespace halemu::fw::step {

/// Pots: accepted angles (range, ROM, step), lost pots rebuilt from the pot chains, filtered
/// speeds, and the pot faults.
void ProcessJoints(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d);

/// Shoes: pad forces, the COP (11)-(12) and its rate, the pad and air-bag checks.
void ProcessShoes(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d);

/// Accelerometer: the fused trunk angle (complementary filter, initial alignment) and its
/// consistency with the pot chain.
void ProcessAccel(const Params& p, const Inputs& in, uint32_t dt_us, State* s, Derived* d);

}  // namespace halemu::fw::step
