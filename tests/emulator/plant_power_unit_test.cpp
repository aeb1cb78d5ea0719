// SPDX-License-Identifier: MIT
// The power unit's motor model and sensors against their documented behaviour.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "halemu/emu/power_unit.hpp"

namespace halemu::emu {
namespace {

constexpr uint64_t kMs = 1000;

/// GIVEN a unit commanded every ms until `last_command_us`, steps it to `until_us`.
void Drive(PowerUnit& unit, double torque_Nm, uint64_t last_command_us, uint64_t until_us,
           uint64_t* t_us) {
  for (; *t_us <= until_us; *t_us += kMs) {
    if (*t_us <= last_command_us) unit.ReceiveCommand(*t_us, {torque_Nm, true});
    unit.Step(*t_us, 1e-3, 0.0, 0.0);
  }
}

TEST(PlantPowerUnit, TorqueDropsAfterTheCommandTimeoutAndNotBefore) {
  PowerUnitParams p;  // 50 ms timeout
  p.timeout_action = TimeoutAction::kTorqueOff;
  p.coulomb_friction_Nm = 0.0;
  PowerUnit unit(p);
  uint64_t t = 0;
  // commands until t = 40 ms (20 N m is reached after 20 ms of 1000 N m/s slew)
  Drive(unit, 20.0, 40 * kMs, 40 * kMs, &t);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 20.0, 1e-3);
  // silence: still on 49 ms after the last command
  for (; t <= 89 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0, 0.0);
  EXPECT_TRUE(unit.State().enabled);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 20.0, 1e-3);
  // at 50 ms: stage off, latched timeout
  unit.Step(t, 1e-3, 0.0, 0.0);
  t += kMs;
  EXPECT_FALSE(unit.State().enabled);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kCommandTimeout);
  // the current decays with the loop lag: 10 ms = 6.7 tau later it is below 0.1 % of 20 N m
  for (; t <= 100 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0, 0.0);
  EXPECT_LT(std::abs(unit.State().motor_torque_Nm), 0.02);
  // the measurement reports why
  NoiseSource noise(1, 1);
  const PowerUnitMeasurement m = unit.Measure(0.0, noise);
  EXPECT_FALSE(m.enabled);
  EXPECT_EQ(m.fault, PowerUnitFault::kCommandTimeout);
}

TEST(PlantPowerUnit, TimeoutIsLatchedUntilDisableThenEnable) {
  for (TimeoutAction action : {TimeoutAction::kTorqueOff, TimeoutAction::kBrake}) {
    PowerUnitParams p;
    p.timeout_action = action;
    PowerUnit unit(p);
    uint64_t t = 0;
    Drive(unit, 10.0, 0, 60 * kMs, &t);
    ASSERT_EQ(unit.State().fault, PowerUnitFault::kCommandTimeout);
    // commands come back with enable: the unit does not resume by itself
    unit.ReceiveCommand(t, {10.0, true});
    unit.Step(t, 1e-3, 0.0, 0.0);
    EXPECT_FALSE(unit.State().enabled);
    // a disable acknowledges, the next enable works
    unit.ReceiveCommand(t, {0.0, false});
    EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
    unit.ReceiveCommand(t, {10.0, true});
    unit.Step(t, 1e-3, 0.0, 0.0);
    EXPECT_TRUE(unit.State().enabled);
  }
}

/// A joint of inertia I driven by one unit and an external load: semi-implicit Euler at
/// 0.1 ms, the unit commanded with `command_Nm` until `last_command_us`.
struct Joint {
  double inertia_kgm2 = 0.5;
  double q_rad = 0.0;
  double qd_radps = 0.0;
  uint64_t t_us = 0;
  /// Runs to until_us with the external load load_Nm; returns the unit's last torque.
  double Run(PowerUnit& unit, double command_Nm, uint64_t last_command_us, double load_Nm,
             uint64_t until_us) {
    double tau = 0.0;
    for (; t_us < until_us; t_us += 100) {
      if (t_us <= last_command_us && t_us % kMs == 0) unit.ReceiveCommand(t_us, {command_Nm, true});
      tau = unit.Step(t_us + 100, 1e-4, q_rad, qd_radps);
      qd_radps += (tau + load_Nm) / inertia_kgm2 * 1e-4;
      q_rad += qd_radps * 1e-4;
    }
    return tau;
  }
};

PowerUnitParams Frictionless(TimeoutAction action) {
  PowerUnitParams p;
  p.timeout_action = action;
  p.coulomb_friction_Nm = 0.0;
  p.viscous_friction_Nms_per_rad = 0.0;
  p.backdrive_breakaway_Nm = 0.0;
  p.backdrive_kinetic_Nm = 0.0;
  p.backdrive_viscous_Nms_per_rad = 0.0;
  p.stick_damping_Nms_per_rad = 0.0;
  return p;
}

TEST(PlantPowerUnit, BrakeTorqueIsMinusDampingTimesSpeedZeroAtStandstill) {
  PowerUnitParams p = Frictionless(TimeoutAction::kBrake);
  p.brake_damping_Nms_per_rad = 20.0;
  p.torque_limit_Nm = 60.0;
  PowerUnit unit(p);
  uint64_t t = 0;
  Drive(unit, 10.0, 10 * kMs, 70 * kMs, &t);
  ASSERT_EQ(unit.State().reaction, UnitReaction::kBrake);
  EXPECT_FALSE(unit.State().enabled);
  // -k omega, whatever the last command was: 20 x 1.5 = 30 N m against the motion
  EXPECT_NEAR(unit.Step(t, 1e-3, 0.2, 1.5), -30.0, 1e-9);
  EXPECT_NEAR(unit.Step(t + kMs, 1e-3, 0.2, -0.5), 10.0, 1e-9);
  EXPECT_NEAR(unit.Step(t + 2 * kMs, 1e-3, 0.2, 0.0), 0.0, 1e-12);  // holds nothing
  // bounded by the winding's rating: 20 x 5 = 100 > 60
  EXPECT_NEAR(unit.Step(t + 3 * kMs, 1e-3, 0.2, 5.0), -60.0, 1e-9);
  // the current sensor sees the braking current: -60 / 6 N m/A = -10 A
  NoiseSource noise(1, 1);
  p.current_noise_A = 0.0;
  EXPECT_NEAR(unit.Measure(0.2, noise).current_A, -10.0, 0.05);
}

TEST(PlantPowerUnit, BrakeLetsALoadedJointSinkAtLoadOverDamping) {
  // a 30 N m load on a braked joint: terminal speed 30 / 60 = 0.5 rad/s (tau_m = I / k =
  // 8 ms, so 0.3 s is steady)
  PowerUnitParams p = Frictionless(TimeoutAction::kBrake);
  p.brake_damping_Nms_per_rad = 60.0;
  PowerUnit unit(p);
  Joint joint;
  joint.Run(unit, 0.0, 10 * kMs, 0.0, 60 * kMs);
  ASSERT_EQ(unit.State().reaction, UnitReaction::kBrake);
  joint.Run(unit, 0.0, 0, 30.0, 400 * kMs);
  EXPECT_NEAR(joint.qd_radps, 30.0 / 60.0, 1e-3);
}

TEST(PlantPowerUnit, HeldJointDeflectsByLoadOverStiffness) {
  PowerUnitParams p = Frictionless(TimeoutAction::kHold);
  p.hold_stiffness_Nm_per_rad = 400.0;
  p.hold_damping_Nms_per_rad = 20.0;
  PowerUnit unit(p);
  Joint joint;
  joint.q_rad = 0.3;
  // commanded 0 N m at rest until 10 ms; the watchdog fires at 60 ms
  joint.Run(unit, 0.0, 10 * kMs, 0.0, 70 * kMs);
  ASSERT_EQ(unit.State().reaction, UnitReaction::kHold);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kCommandTimeout);
  EXPECT_FALSE(unit.State().enabled);  // reported: no longer under its master's control
  EXPECT_NEAR(unit.State().hold_angle_rad, 0.3, 1e-12);
  // a 40 N m load: deflection 40 / 400 = 0.1 rad once settled (zeta = 20 / (2 sqrt(400 x
  // 0.5)) = 0.71, wn = 28 rad/s: settled well within 1 s)
  joint.Run(unit, 0.0, 0, 40.0, 1070 * kMs);
  EXPECT_NEAR(joint.q_rad - 0.3, 40.0 / 400.0, 1e-3);
  EXPECT_NEAR(joint.qd_radps, 0.0, 1e-3);
}

TEST(PlantPowerUnit, HoldKeepsTheTorqueItWasGivingThenBrakes) {
  // the joint carries a 20 N m load balanced by a 20 N m command: at the timeout the hold
  // keeps the 20 N m (no deflection), after hold_duration the brake lets it sink at 20 / 60
  PowerUnitParams p = Frictionless(TimeoutAction::kHold);
  p.hold_duration_us = 500 * kMs;
  p.brake_damping_Nms_per_rad = 60.0;
  PowerUnit unit(p);
  Joint joint;
  joint.Run(unit, 20.0, 100 * kMs, -20.0, 100 * kMs);  // the command balances the load
  joint.qd_radps = 0.0;  // (the master's loop brought it to rest; the ramp-up moved it)
  const double q0 = joint.q_rad;
  joint.Run(unit, 20.0, 100 * kMs, -20.0, 500 * kMs);  // silence from 100 ms, timeout 150
  ASSERT_EQ(unit.State().reaction, UnitReaction::kHold);
  EXPECT_NEAR(unit.State().hold_feedforward_Nm, 20.0, 1e-3);
  EXPECT_NEAR(joint.q_rad, q0, 1e-4);
  joint.Run(unit, 20.0, 0, -20.0, 1000 * kMs);  // the hold ended at 650 ms
  EXPECT_EQ(unit.State().reaction, UnitReaction::kBrake);
  EXPECT_NEAR(joint.qd_radps, -20.0 / 60.0, 1e-3);
}

TEST(PlantPowerUnit, HoldIsTakenBackByAnEnableWithoutATorqueStep) {
  PowerUnitParams p = Frictionless(TimeoutAction::kHold);
  PowerUnit unit(p);
  Joint joint;
  joint.Run(unit, 20.0, 100 * kMs, -20.0, 300 * kMs);
  ASSERT_EQ(unit.State().reaction, UnitReaction::kHold);
  const double held = unit.State().motor_torque_Nm;
  // the master comes back commanding 20 N m, enabled: operation enabled again, from the
  // hold's torque (a step would be visible as a dip of one current-loop lag)
  unit.ReceiveCommand(joint.t_us, {20.0, true});
  EXPECT_EQ(unit.State().reaction, UnitReaction::kNone);
  EXPECT_TRUE(unit.State().enabled);
  EXPECT_EQ(unit.State().fault, PowerUnitFault::kNone);
  double lowest = held;
  for (int k = 0; k < 20; ++k) {
    lowest = std::min(lowest, unit.Step(joint.t_us + 100 * (k + 1), 1e-4, joint.q_rad, 0.0));
  }
  EXPECT_NEAR(lowest, held, 0.05);
  // a disable instead ends any reaction: the joint is free
  PowerUnit other(p);
  Joint j2;
  j2.Run(other, 20.0, 100 * kMs, -20.0, 300 * kMs);
  other.ReceiveCommand(j2.t_us, {0.0, false});
  EXPECT_EQ(other.State().reaction, UnitReaction::kNone);
  for (int k = 0; k < 200; ++k) other.Step(j2.t_us + 100 * (k + 1), 1e-4, j2.q_rad, 0.0);
  EXPECT_NEAR(other.State().motor_torque_Nm, 0.0, 1e-3);
}

TEST(PlantPowerUnit, NoTimeoutBeforeTheFirstCommand) {
  PowerUnit unit;
  for (uint64_t t = 0; t <= 200 * kMs; t += kMs) unit.Step(t, 1e-3, 0.0, 0.0);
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
  for (int k = 1; k <= 1000; ++k) unit.Step(static_cast<uint64_t>(k) * 10, dt, 0.0, 0.0);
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
  for (int k = 1; k <= 20; ++k) unit.Step(static_cast<uint64_t>(k) * 100, 1e-4, 0.0, 0.0);
  EXPECT_NEAR(unit.State().motor_torque_Nm, 10.0 * (1.0 - std::exp(-1.0)), 1e-9);
}

TEST(PlantPowerUnit, RunningGearFrictionOpposesMotionWhileEnabled) {
  PowerUnitParams p;
  p.coulomb_friction_Nm = 0.3;
  p.viscous_friction_Nms_per_rad = 0.05;
  p.current_loop_tau_s = 1e-9;  // the zero command's motor torque at once
  PowerUnit unit(p);
  unit.ReceiveCommand(0, {0.0, true});
  // 1 rad/s: -(0.3 tanh(50) + 0.05) = -0.35
  EXPECT_NEAR(unit.Step(0, 1e-3, 0.0, 1.0), -0.35, 1e-9);
  EXPECT_NEAR(unit.Step(kMs, 1e-3, 0.0, -2.0), 0.4, 1e-9);
  EXPECT_NEAR(unit.Step(2 * kMs, 1e-3, 0.0, 0.0), 0.0, 1e-12);
}

/// The off unit's back-drive figures of these tests: breakaway 3, kinetic 2.4 N m, no
/// viscous part (the hand calculations below are exact for the Coulomb part).
PowerUnitParams OffUnit(double stick_damping_Nms_per_rad = 30.0) {
  PowerUnitParams p;
  p.backdrive_breakaway_Nm = 3.0;
  p.backdrive_kinetic_Nm = 2.4;
  p.backdrive_viscous_Nms_per_rad = 0.0;
  p.stick_stiffness_Nm_per_rad = 1000.0;
  p.stick_damping_Nms_per_rad = stick_damping_Nms_per_rad;
  return p;
}

/// A joint of inertia I on an off unit with a constant load: semi-implicit Euler at the
/// plant's 1 ms physics step (the engines integrate joint torques that way).
struct OffJoint {
  double inertia_kgm2;
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double max_abs_qd_radps = 0.0;
  int friction_sign_changes = 0;
  void Run(PowerUnit& unit, double load_Nm, int steps) {
    double last = 0.0;
    for (int k = 0; k < steps; ++k) {
      const double tau = unit.Step(0, 1e-3, q_rad, qd_radps);
      if (tau * last < 0.0) ++friction_sign_changes;
      if (tau != 0.0) last = tau;
      qd_radps += (tau + load_Nm) / inertia_kgm2 * 1e-3;
      q_rad += qd_radps * 1e-3;
      max_abs_qd_radps = std::max(max_abs_qd_radps, std::abs(qd_radps));
    }
  }
};

TEST(PlantPowerUnit, AnOffUnitHoldsALoadBelowBreakawayWithoutChatter) {
  // the knee (I 0.3, the scenario's stick damping 30) and the lifted foot's ankle (I 0.015,
  // damping 6), never enabled since power-on: a load of 0.9 x breakaway, applied at once,
  // holds; the joint deflects load / k and comes to rest, and the friction never changes
  // sign (no stick-slip chatter at the step)
  for (const auto& [inertia, damping] : {std::pair{0.3, 30.0}, std::pair{0.015, 6.0}}) {
    for (const double load : {2.7, -2.7}) {
      PowerUnit unit(OffUnit(damping));
      OffJoint joint{inertia};
      joint.Run(unit, load, 3000);
      SCOPED_TRACE(inertia);
      EXPECT_FALSE(unit.State().slipping);
      EXPECT_NEAR(joint.q_rad, load / 1000.0, 1e-5);
      EXPECT_LT(std::abs(joint.qd_radps), 1e-4);
      EXPECT_EQ(joint.friction_sign_changes, 0);
      EXPECT_NEAR(unit.State().friction_Nm, -load, 1e-3);
    }
  }
}

TEST(PlantPowerUnit, AboveBreakawayAnOffUnitsJointAcceleratesAgainstTheKineticTorque) {
  // 5 N m on the knee (I 0.3): breaks away within tens of ms (at the deflection 3 / 1000
  // rad), then qdd = (5 - 2.4) / 0.3 = 8.67 rad/s^2
  PowerUnit unit(OffUnit());
  OffJoint joint{0.3};
  joint.Run(unit, 5.0, 100);
  ASSERT_TRUE(unit.State().slipping);
  const double qd_100ms = joint.qd_radps;
  joint.Run(unit, 5.0, 400);
  const double qdd = (5.0 - 2.4) / 0.3;
  EXPECT_NEAR((joint.qd_radps - qd_100ms) / 0.4, qdd, 1e-6 * qdd);
  EXPECT_NEAR(unit.State().friction_Nm, -2.4, 1e-9);
  // the load taken off: kinetic friction decelerates it at 2.4 / 0.3, and it sticks again
  // within qd / 8 s (plus the step) and stays there
  const double qd_release = joint.qd_radps;
  const int steps_to_stop = static_cast<int>(std::ceil(qd_release / (2.4 / 0.3) / 1e-3));
  joint.Run(unit, 0.0, steps_to_stop + 2);
  EXPECT_FALSE(unit.State().slipping);
  joint.max_abs_qd_radps = 0.0;
  joint.Run(unit, 0.0, 1000);
  EXPECT_LT(joint.max_abs_qd_radps, 0.02);
  EXPECT_LT(std::abs(joint.qd_radps), 1e-4);
}

TEST(PlantPowerUnit, BackdriveResistanceOnlyWhileTheUnitDeliversNoTorque) {
  PowerUnitParams p = OffUnit();
  p.current_loop_tau_s = 1e-9;
  PowerUnit unit(p);
  // never enabled: held
  OffJoint joint{0.3};
  joint.Run(unit, 2.0, 500);
  EXPECT_NEAR(joint.q_rad, 0.002, 1e-5);
  // enabled with a zero command: only the running gear's 0.3 N m, the load turns it
  unit.ReceiveCommand(0, {0.0, true});
  joint.Run(unit, 2.0, 100);
  EXPECT_GT(joint.qd_radps, 0.5);
  EXPECT_FALSE(unit.State().backdriven);
  // disabled (torque off): stuck again wherever it is, it holds 2 N m after its slip ends
  unit.ReceiveCommand(0, {0.0, false});
  joint.Run(unit, 2.0, 2000);
  EXPECT_TRUE(unit.State().backdriven);
  EXPECT_LT(std::abs(joint.qd_radps), 1e-4);
}

TEST(PlantPowerUnit, AShortedOffUnitAlsoBrakes) {
  // off_state shorted: a 30 N m load sinks at (30 - 2.4) / (60) rad/s once slipping
  PowerUnitParams p = OffUnit();
  p.off_state = OffState::kShorted;
  p.brake_damping_Nms_per_rad = 60.0;
  PowerUnit unit(p);
  OffJoint joint{0.3};
  joint.Run(unit, 30.0, 500);
  EXPECT_NEAR(joint.qd_radps, (30.0 - 2.4) / 60.0, 1e-3);
  // open (the default): the same load accelerates freely against the kinetic torque
  PowerUnit open(OffUnit());
  OffJoint free_joint{0.3};
  free_joint.Run(open, 30.0, 500);
  EXPECT_GT(free_joint.qd_radps, 10.0 * (30.0 - 2.4) / 60.0);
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
    unit.Step(static_cast<uint64_t>(k) * kMs, 1e-3, 0.0, 0.0);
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
