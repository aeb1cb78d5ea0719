// SPDX-License-Identifier: MIT
#include "halemu/fw/cop_loss.hpp"

namespace halemu::fw::step {

const Derived& CopFreeLawInputs(const Params& p, const Derived& d, State* s, Derived* scratch) {
  SupervisorState& sup = s->supervisor;
  const bool cop_lost = !d.cop_ok || (sup.fault_bits & kCopFaults) != 0;
  if (!cop_lost) {
    sup.last_feet_load_N = d.cop.total_N;
    return d;
  }
  const bool carried = sup.last_feet_load_N >= p.cop_loss_min_load_N_per_kg * p.total_mass_kg;
  if (!p.cop_loss_com_law || s->phase != Phase::kStanding || !carried) return d;
  *scratch = d;
  scratch->cop.total_N = sup.last_feet_load_N;
  scratch->cop.foot_load_N[kLeft] = 0.5F * sup.last_feet_load_N;
  scratch->cop.foot_load_N[kRight] = 0.5F * sup.last_feet_load_N;
  s->ankle_angle_mode = false;
  return *scratch;
}

}  // namespace halemu::fw::step
