// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>

#include "halemu/fw/step_context.hpp"

/// Step's balance and joint laws: (7)-(9) with the gravity compensation (15)-(17), the knee
/// spring, the weight sharing between the legs and the seated output (docs/controller.md
/// section 4).
namespace halemu::fw::step {

/// The model CoM (13) in each leg's posture and its filtered rate into `d`, for (7).
void UpdateModelCom(const Params& p, uint32_t dt_us, State* s, Derived* d);

/// The upper body's share of each leg, filtered (load_share_rule).
void LoadShare(const Params& p, const Derived& d, uint32_t dt_us, State* s);

/// (7)-(9) with (15)-(17) and the knee spring, per leg, before limits; `gravity` gets the
/// gravity terms used.
void ControlLaw(const Params& p, const Derived& d, float dt_s, State* s,
                std::array<float, kNumJoints>* tau, std::array<float, kNumJoints>* gravity);

/// Phase-0 output: the knee spring cancelled (legs free), everything else passive.
void SeatedTorque(const Params& p, const Derived& d, std::array<float, kNumJoints>* tau);

}  // namespace halemu::fw::step
