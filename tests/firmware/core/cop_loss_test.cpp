// SPDX-License-Identifier: MIT
// Standing with the shoes lost (issue 21; docs/safety.md, "The shoes lost standing"): the
// ankle law's inputs without the COP, on hand-made states.
#include "halemu/fw/cop_loss.hpp"

#include <gtest/gtest.h>

#include "halemu/fw/controller.hpp"

namespace halemu::fw::step {
namespace {

struct Standing {
  Params p = DefaultParams();
  State s{};
  Derived d{};
  Derived scratch{};
  Standing() {
    s.phase = Phase::kStanding;
    d.cop_ok = true;
    d.cop.total_N = 0.95F * p.total_mass_kg * 9.81F;
    d.cop.foot_load_N = {0.6F * d.cop.total_N, 0.4F * d.cop.total_N};
  }
};

TEST(CopLoss, WithTheShoesTheLawHasTheMeasuredInputsAndTheLoadIsRemembered) {
  Standing x;
  const Derived& in = CopFreeLawInputs(x.p, x.d, &x.s, &x.scratch);
  EXPECT_EQ(&in, &x.d);
  EXPECT_FLOAT_EQ(x.s.supervisor.last_feet_load_N, x.d.cop.total_N);
}

TEST(CopLoss, TheShoesLostStandingTheLawGoesOnWithTheLastGoodLoad) {
  Standing x;
  const float good_N = x.d.cop.total_N;
  CopFreeLawInputs(x.p, x.d, &x.s, &x.scratch);
  // the shoe frames stop: the COP unusable, the fault latched, the pads read nothing
  x.s.supervisor.fault_bits |= kFaultShoeTimeout;
  x.d.cop_ok = false;
  x.d.cop.total_N = 0.0F;
  x.d.cop.foot_load_N = {0.0F, 0.0F};
  x.s.ankle_angle_mode = true;  // what the supervisor chose for a lost COP
  const Derived& in = CopFreeLawInputs(x.p, x.d, &x.s, &x.scratch);
  EXPECT_EQ(&in, &x.scratch);
  EXPECT_FLOAT_EQ(in.cop.total_N, good_N);
  EXPECT_FLOAT_EQ(in.cop.foot_load_N[kLeft] + in.cop.foot_load_N[kRight], good_N);
  EXPECT_FALSE(x.s.ankle_angle_mode);                        // the CoM law, not the angle hold
  EXPECT_FLOAT_EQ(x.s.supervisor.last_feet_load_N, good_N);  // not overwritten by the loss
}

TEST(CopLoss, NotInTheTransfersNorWhenTheFeetDidNotCarryHimNorSwitchedOff) {
  Standing rising;
  CopFreeLawInputs(rising.p, rising.d, &rising.s, &rising.scratch);
  rising.s.phase = Phase::kSitToStand;
  rising.s.supervisor.fault_bits |= kFaultShoeTimeout;
  rising.s.ankle_angle_mode = true;
  EXPECT_EQ(&CopFreeLawInputs(rising.p, rising.d, &rising.s, &rising.scratch), &rising.d);
  EXPECT_TRUE(rising.s.ankle_angle_mode);
  Standing light;
  light.d.cop.total_N = 0.4F * light.p.total_mass_kg * 9.81F;  // his arms carried him
  CopFreeLawInputs(light.p, light.d, &light.s, &light.scratch);
  light.s.supervisor.fault_bits |= kFaultFrfRange;
  EXPECT_EQ(&CopFreeLawInputs(light.p, light.d, &light.s, &light.scratch), &light.d);
  Standing off;
  off.p.cop_loss_com_law = false;
  CopFreeLawInputs(off.p, off.d, &off.s, &off.scratch);
  off.s.supervisor.fault_bits |= kFaultShoeTimeout;
  EXPECT_EQ(&CopFreeLawInputs(off.p, off.d, &off.s, &off.scratch), &off.d);
}

}  // namespace
}  // namespace halemu::fw::step
