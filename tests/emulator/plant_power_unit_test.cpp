// SPDX-License-Identifier: MIT
// The power unit's motor model and sensors against their documented behaviour.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/power_unit.hpp"

namespace halemu::emu {
namespace {

constexpr uint64_t kMs = 1000;

/// GIVEN a unit commanded every ms until `last_command_us`, steps it to `until_us`.
void Drive(PowerUnit& unit, double torque_Nm, uint64_t last_command_us, uint64_t until_us,
           uint64_t* t_us) {
  for (; *t_us <= until_us; *t_us += kMs) {
    if (*t_us <= last_command_us) unit.ReceiveCommand(*t_us, {torque_Nm, true});
    unit.Step(*t_us, 1e-3, 0.0);
  }
}

TEST(PlantPowerUnit, TorqueDropsAfterTheCommandTimeoutAndNotBefore) {
  PowerUnitParams p;  // 50 ms timeout
  p.coulomb_friction_Nm = 0.0;
  PowerUnit unit(p);
  uint64_t t = 0;
  // commands until t = 40 ms (20 N m is reached after 20 ms of 1000 N m/s slew)
  Drive(unit, 20.0, 40 * kMs, 40 * kMs, &t);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 20.0, 1e-3);
  // silence: still on 49 ms after the last command
  for (; t <= 89 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0);
  EXPECT_TRUE(unit.State().enabled);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 20.0, 1e-3);
  // at 50 ms: stage off, latched timeout
  unit.Step(t, 1e-3, 0.0);
  t += kMs;
  EXPECT_FALSE(unit.State().enabled);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kCommandTimeout);
  // the current decays with the loop lag: 10 ms = 6.7 tau later it is below 0.1 % of 20 N m
  for (; t <= 100 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0);
  EXPECT_LT(std::abs(unit.State().motor_torque_Nm), 0.02);
  // the measurement reports why
  NoiseSource noise(1, 1);
  const PowerUnitMeasurement m = unit.Measure(0.0, noise);
  EXPECT_FALSE(m.enabled);
  EXPECT_EQ(m.fault, PowerUnitFault::kCommandTimeout);
}

TEST(PlantPowerUnit, TimeoutIsLatchedUntilDisableThenEnable) {
  PowerUnit unit;
  uint64_t t = 0;
  Drive(unit, 10.0, 0, 60 * kMs, &t);
  ASSERT_EQ(unit.State().fault, PowerUnitFault::kCommandTimeout);
  // commands come back with enable: the unit does not resume by itself
  unit.ReceiveCommand(t, {10.0, true});
  unit.Step(t, 1e-3, 0.0);
  EXPECT_FALSE(unit.State().enabled);
  // a disable acknowledges, the next enable works
  unit.ReceiveCommand(t, {0.0, false});
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
  unit.ReceiveCommand(t, {10.0, true});
  unit.Step(t, 1e-3, 0.0);
  EXPECT_TRUE(unit.State().enabled);
}

TEST(PlantPowerUnit, NoTimeoutBeforeTheFirstCommand) {
  PowerUnit unit;
  for (uint64_t t = 0; t <= 200 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
  EXPECT_FALSE(unit.State().enabled);
}

TEST(PlantPowerUnit, SaturatesAtItsRating) {
  PowerUnitParams p;
  p.torque_limit_Nm = 60.0;
  p.coulomb_friction_Nm = 0.0;
  PowerUnit unit(p);
  uint64_t t = 0;
  Drive(unit, 200.0, 200 * kMs, 200 * kMs, &t);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 60.0, 1e-9);
  Drive(unit, -500.0, 400 * kMs, 400 * kMs, &t);
  EXPECT_NEAR(unit.State().motor_torque_Nm, -60.0, 1e-9);
}

TEST(PlantPowerUnit, SlewLimitAndCurrentLagFollowTheRampResponse) {
  PowerUnitParams p;  // 1000 N m/s, tau 1.5 ms
  p.coulomb_friction_Nm = 0.0;
  PowerUnit unit(p);
  // 10 us steps: the reference ramps at R = 1000 N m/s; a first-order lag's ramp response is
  // y(t) = R (t - tau (1 - e^{-t/tau})); at 10 ms: 1000 (0.01 - 0.0015 (1 - e^{-6.667})) = 8.5019
  const double dt = 1e-5;
  unit.ReceiveCommand(0, {50.0, true});
  for (int k = 1; k <= 1000; ++k) unit.Step(static_cast<uint64_t>(k) * 10, dt, 0.0);
  EXPECT_NEAR(unit.State().reference_Nm, 10.0, 1e-9);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 8.5019, 0.02);
}

TEST(PlantPowerUnit, CurrentLoopIsFirstOrderWithItsTimeConstant) {
  PowerUnitParams p;
  p.torque_rate_limit_Nm_per_s = 1e12;  // no slew limit: a clean step
  p.coulomb_friction_Nm = 0.0;
  p.current_loop_tau_s = 0.002;
  PowerUnit unit(p);
  unit.ReceiveCommand(0, {10.0, true});
  // after one time constant 1 - 1/e of the step
  for (int k = 1; k <= 20; ++k) unit.Step(static_cast<uint64_t>(k) * 100, 1e-4, 0.0);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 10.0 * (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(PlantPowerUnit, GearFrictionOpposesMotionEvenWhenDisabled) {
  PowerUnitParams p;
  p.coulomb_friction_Nm = 0.3;
  p.viscous_friction_Nms_per_rad = 0.05;
  PowerUnit unit(p);
  // 1 rad/s: -(0.3 tanh(50) + 0.05) = -0.35
  EXPECT_NEAR(unit.Step(0, 1e-3, 1.0), -0.35, 1e-9);
  EXPECT_NEAR(unit.Step(kMs, 1e-3, -2.0), 0.4, 1e-9);
  EXPECT_NEAR(unit.Step(2 * kMs, 1e-3, 0.0), 0.0, 1e-12);
}

TEST(PlantPowerUnit, NonFiniteCommandIsIgnored) {
  PowerUnit unit;
  unit.ReceiveCommand(0, {std::nan(""), true});
  EXPECT_FALSE(unit.State().heard_command);
  EXPECT_FALSE(unit.State().enabled);
}

TEST(PlantPowerUnit, PotentiometerNominalCalibrationAndQuantisation) {
  // counts = 2048 + theta / 1.4490e-3 rounded: 0.5 rad -> 2048 + 345.07 = 2393.07 -> 2393
  EXPECT_EQ(NominalPotCounts(0.5), 2393);
  // -1.2 rad -> 2048 - 828.16 = 1219.84 -> 1220
  EXPECT_EQ(NominalPotCounts(-1.2), 1220);
  EXPECT_EQ(NominalPotCounts(0.0), 2048);
  // 12-bit range
  EXPECT_EQ(NominalPotCounts(4.0), 4095);
  EXPECT_EQ(NominalPotCounts(-4.0), 0);
  // the device without noise reads exactly that; angles within one count read the same
  PowerUnitParams p;
  p.pot_noise_counts = 0.0;
  PowerUnit unit(p);
  NoiseSource noise(3, 1);
  EXPECT_EQ(unit.Measure(0.5, noise).pot_counts, 2393);
  EXPECT_EQ(unit.Measure(0.5 + 0.4 * kPotRadPerCount, noise).pot_counts, 2393);
  EXPECT_EQ(unit.Measure(0.5 + 0.6 * kPotRadPerCount, noise).pot_counts, 2394);
  // a mounting offset of 0.01 rad shifts by 6.9 counts: 2048 + 351.97 -> 2400
  p.pot_offset_rad = 0.01;
  PowerUnit offset(p);
  EXPECT_EQ(offset.Measure(0.5, noise).pot_counts, 2400);
}

TEST(PlantPowerUnit, PotentiometerNoiseHasItsStatistics) {
  PowerUnitParams p;
  p.pot_noise_counts = 2.0;
  PowerUnit unit(p);
  NoiseSource noise(11, 1);
  const double theta = 0.3;
  const double ideal = 2048.0 + theta / kPotRadPerCount;
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double c = unit.Measure(theta, noise).pot_counts;
    sum += c;
    sum2 += c * c;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, ideal, 0.1);
  // Gaussian 2 counts plus rounding (1/12 count^2): sqrt(4 + 0.0833) = 2.02
  EXPECT_NEAR(sd, 2.02, 0.08);
}

TEST(PlantPowerUnit, CurrentIsTorqueOverTorqueConstantQuantised) {
  PowerUnitParams p;
  p.current_noise_A = 0.0;
  p.torque_rate_limit_Nm_per_s = 1e12;
  p.coulomb_friction_Nm = 0.0;
  p.torque_constant_Nm_per_A = 6.0;
  PowerUnit unit(p);
  for (int k = 1; k <= 40; ++k) {
    unit.ReceiveCommand(static_cast<uint64_t>(k) * kMs, {31.0, true});
    unit.Step(static_cast<uint64_t>(k) * kMs, 1e-3, 0.0);
  }
  NoiseSource noise(1, 1);
  const PowerUnitMeasurement m = unit.Measure(0.0, noise);
  // 31 / 6 = 5.1667 A -> 5.17 A at 0.01 A; estimate 5.17 * 6 = 31.02 N m
  EXPECT_NEAR(m.current_A, 5.17, 1e-9);
  EXPECT_NEAR(m.torque_estimate_Nm, 31.02, 1e-9);
  EXPECT_TRUE(m.enabled);
  // alive counts samples
  EXPECT_EQ(unit.Measure(0.0, noise).alive, m.alive + 1);
}

}  // namespace
}  // namespace halemu::emu
