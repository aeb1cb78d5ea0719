// SPDX-License-Identifier: MIT
#pragma once

#include "halemu/fw/step_context.hpp"

/// Standing with the shoes lost (issue 21; docs/safety.md, "The shoes lost standing"): the
/// control law's balance without the COP. The ankle law (7) regulates the model CoM (13),
/// computed from the joint angles, not the measured COP; the feet's measured load enters it
/// only as the weight its static term holds above the feet and as the foot-statics bound.
/// With the shoes lost that law can go on with the load the feet carried at their last good
/// sample, instead of the angle hold (the angle hold let his CoM creep behind his heels).
namespace halemu::fw::step {

/// Keeps the feet's load of the last period with usable shoes, and returns the inputs the
/// control law is to use: `d` itself, or (cop_loss_com_law on, standing, the COP lost or a
/// shoe fault latched, the feet having carried at least cop_loss_min_load_N_per_kg of
/// total_mass_kg at their last good sample) a copy in `scratch` whose total load is that
/// remembered one, with the ankles taken out of the angle hold. Before ControlLaw.
const Derived& CopFreeLawInputs(const Params& p, const Derived& d, State* s, Derived* scratch);

}  // namespace halemu::fw::step
