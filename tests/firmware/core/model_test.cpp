// SPDX-License-Identifier: MIT
// The model equations (13)-(17) against independent calculations: explicit forward
// kinematics of the link centres of mass, the numerical gradient of the potential energy,
// and hand-computed postures.
#include "halemu/fw/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace halemu::fw {
namespace {

constexpr double kG = 9.81;

// Independent kinematics: positions (x, z) of the three link CoMs from the joint angles,
// built point by point from the convention (shank from the ankle, thigh from the knee,
// HAT from the hip; absolute angles from the vertical, forward positive).
struct Com {
  double x[3];
  double z[3];
};
Com ComPositions(const LinkModel& m, double hip, double knee, double ankle) {
  const double phi1 = ankle;
  const double phi2 = ankle - knee;
  const double phi3 = ankle - knee + hip;
  const double knee_x = m.l1_m * std::sin(phi1);
  const double knee_z = m.l1_m * std::cos(phi1);
  const double hip_x = knee_x + m.l2_m * std::sin(phi2);
  const double hip_z = knee_z + m.l2_m * std::cos(phi2);
  Com c{};
  c.x[0] = m.s1_m * std::sin(phi1);
  c.z[0] = m.s1_m * std::cos(phi1);
  c.x[1] = knee_x + m.s2_m * std::sin(phi2);
  c.z[1] = knee_z + m.s2_m * std::cos(phi2);
  c.x[2] = hip_x + m.s3_m * std::sin(phi3);
  c.z[2] = hip_z + m.s3_m * std::cos(phi3);
  return c;
}
double ComX(const LinkModel& m, double hip, double knee, double ankle) {
  const Com c = ComPositions(m, hip, knee, ankle);
  const double mass[3] = {m.m1_kg, m.m2_kg, m.m3_kg};
  double num = 0.0;
  double den = 0.0;
  for (int i = 0; i < 3; ++i) {
    num += mass[i] * c.x[i];
    den += mass[i];
  }
  return num / den;
}
double Potential(const LinkModel& m, double hip, double knee, double ankle) {
  const Com c = ComPositions(m, hip, knee, ankle);
  return kG * (m.m1_kg * c.z[0] + m.m2_kg * c.z[1] + m.m3_kg * c.z[2]);
}

LegAngles Angles(double hip, double knee, double ankle) {
  LegAngles q;
  q.hip_rad = static_cast<float>(hip);
  q.knee_rad = static_cast<float>(knee);
  q.ankle_rad = static_cast<float>(ankle);
  return q;
}

TEST(ModelCop, EqualsCentreOfMassOfExplicitKinematics) {
  const LinkModel m = WholeBodyModel(DefaultParams());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ankle(-0.4, 0.4);
  std::uniform_real_distribution<double> knee(0.0, 1.9);
  std::uniform_real_distribution<double> hip(0.0, 2.2);
  for (int i = 0; i < 500; ++i) {
    const double a = ankle(rng);
    const double k = knee(rng);
    const double h = hip(rng);
    EXPECT_NEAR(ModelCop(m, Angles(h, k, a)), ComX(m, h, k, a), 1e-5);
  }
}

TEST(ModelCop, SeatedPostureHasTheHipBehindTheFeet) {
  // knee 90, hip 90, ankle 0: thigh horizontal, hip l2 behind the knee, trunk upright
  const LinkModel m = WholeBodyModel(DefaultParams());
  const double expected = -(m.m2_kg * m.s2_m + m.m3_kg * m.l2_m) / (m.m1_kg + m.m2_kg + m.m3_kg);
  EXPECT_NEAR(ModelCop(m, Angles(M_PI / 2, M_PI / 2, 0.0)), expected, 1e-5);
  EXPECT_LT(expected, -0.15);
}

TEST(HipForCop, InvertsTheForwardModelOverTheReachableRange) {
  const Params p = DefaultParams();
  const LinkModel m = WholeBodyModel(p);
  int checked = 0;
  // grid over ankle, knee and trunk angle within the allowed lean
  for (double a = -0.4; a <= 0.4; a += 0.05) {
    for (double k = 0.0; k <= 1.9; k += 0.05) {
      for (double phi3 = p.trunk_ref_min_rad + 0.01; phi3 <= p.trunk_ref_max_rad - 0.01;
           phi3 += 0.05) {
        const double h = phi3 - (a - k);
        const float x = ModelCop(m, Angles(h, k, a));
        const HipFromCop inv = HipForCop(m, static_cast<float>(a), static_cast<float>(k), x,
                                         p.trunk_ref_min_rad, p.trunk_ref_max_rad);
        ASSERT_FALSE(inv.saturated) << "a=" << a << " k=" << k << " phi3=" << phi3;
        ASSERT_NEAR(inv.hip_rad, h, 2e-4) << "a=" << a << " k=" << k << " phi3=" << phi3;
        // and forward of the inverse gives the request back (independent kinematics)
        ASSERT_NEAR(ComX(m, inv.hip_rad, k, a), x, 1e-5);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 10000);
}

TEST(HipForCop, UnreachableRequestSaturatesAtTheNearestReachableCop) {
  const Params p = DefaultParams();
  const LinkModel m = WholeBodyModel(p);
  // seated with the thigh horizontal: no trunk lean brings the CoM 0.10 m forward
  const double a = 0.0;
  const double k = M_PI / 2;
  const HipFromCop inv = HipForCop(m, 0.0F, static_cast<float>(k), 0.10F, p.trunk_ref_min_rad,
                                   p.trunk_ref_max_rad);
  EXPECT_TRUE(inv.saturated);
  // the nearest reachable COP over the allowed trunk range, found by brute force
  double best = -1e9;
  for (double phi3 = p.trunk_ref_min_rad; phi3 <= p.trunk_ref_max_rad + 1e-9; phi3 += 1e-4) {
    best = std::max(best, ComX(m, phi3 - (a - k), k, a));
  }
  EXPECT_NEAR(ComX(m, inv.hip_rad, k, a), best, 1e-4);
  // a request far behind saturates at the other end
  const HipFromCop back = HipForCop(m, 0.0F, 0.0F, -0.5F, p.trunk_ref_min_rad, p.trunk_ref_max_rad);
  EXPECT_TRUE(back.saturated);
  EXPECT_NEAR(back.hip_rad, p.trunk_ref_min_rad, 1e-5);
}

TEST(GravityCompensation, EqualsTheGradientOfThePotentialEnergy) {
  const Params p = DefaultParams();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ankle(-0.4, 0.4);
  std::uniform_real_distribution<double> knee(0.0, 1.9);
  std::uniform_real_distribution<double> hip(-0.2, 2.2);
  std::uniform_real_distribution<double> share(0.2, 0.8);
  for (int i = 0; i < 300; ++i) {
    const LinkModel m = LegModel(p, static_cast<float>(share(rng)));
    const double a = ankle(rng);
    const double k = knee(rng);
    const double h = hip(rng);
    const GravityTorque g =
        GravityCompensation(m, Angles(h, k, a), static_cast<float>(kG));
    // holding torque = +dV/dq (the actuator balances the generalised gravity force -dV/dq)
    const double e = 1e-6;
    const double dv_dh = (Potential(m, h + e, k, a) - Potential(m, h - e, k, a)) / (2 * e);
    const double dv_dk = (Potential(m, h, k + e, a) - Potential(m, h, k - e, a)) / (2 * e);
    const double dv_da = (Potential(m, h, k, a + e) - Potential(m, h, k, a - e)) / (2 * e);
    EXPECT_NEAR(g.hip_Nm, dv_dh, 2e-3);
    EXPECT_NEAR(g.knee_Nm, dv_dk, 2e-3);
    EXPECT_NEAR(g.ankle_Nm, dv_da, 2e-3);
  }
}

TEST(GravityCompensation, PrintedAnkleEquationMissesTheHatTermOnTheShank) {
  // printed (15): g [m1 s1 s(phi1) + m2 (l1 s(phi1) + s2 s(phi2)) + m3 (l2 s(phi2) + s3 s(phi3))]
  const LinkModel m = LegModel(DefaultParams(), 0.5F);
  const double a = 0.2;
  const double k = 0.6;
  const double h = 0.5;
  const double phi1 = a;
  const double phi2 = a - k;
  const double phi3 = a - k + h;
  const double printed = kG * (m.m1_kg * m.s1_m * std::sin(phi1) +
                               m.m2_kg * (m.l1_m * std::sin(phi1) + m.s2_m * std::sin(phi2)) +
                               m.m3_kg * (m.l2_m * std::sin(phi2) + m.s3_m * std::sin(phi3)));
  const double e = 1e-6;
  const double gradient = (Potential(m, h, k, a + e) - Potential(m, h, k, a - e)) / (2 * e);
  const GravityTorque g = GravityCompensation(m, Angles(h, k, a), static_cast<float>(kG));
  // ours matches the gradient; the printed form misses m3 l1 sin(phi1) (and has the sign of
  // a moment, not of the holding torque)
  EXPECT_NEAR(g.ankle_Nm, gradient, 2e-3);
  EXPECT_NEAR(-gradient - printed, kG * m.m3_kg * m.l1_m * std::sin(phi1), 2e-3);
  EXPECT_GT(std::fabs(-gradient - printed), 5.0);
}

TEST(GravityCompensation, HandCasesHaveTheRightSigns) {
  const Params p = DefaultParams();
  const LinkModel m = LegModel(p, 0.5F);
  // upright and straight: nothing to hold
  const GravityTorque up = GravityCompensation(m, Angles(0, 0, 0), static_cast<float>(kG));
  EXPECT_NEAR(up.hip_Nm, 0.0, 1e-6);
  EXPECT_NEAR(up.knee_Nm, 0.0, 1e-6);
  EXPECT_NEAR(up.ankle_Nm, 0.0, 1e-6);
  // seated, thigh horizontal, trunk upright: the knee must extend by g (m2 s2 + m3 l2)
  const GravityTorque seat =
      GravityCompensation(m, Angles(M_PI / 2, M_PI / 2, 0), static_cast<float>(kG));
  EXPECT_NEAR(seat.knee_Nm, -kG * (m.m2_kg * m.s2_m + m.m3_kg * m.l2_m), 1e-3);
  EXPECT_NEAR(seat.hip_Nm, 0.0, 1e-4);
  // trunk leaning forward 30 deg on a straight leg: hip extends by g m3 s3 sin 30
  const GravityTorque lean =
      GravityCompensation(m, Angles(M_PI / 6, 0, 0), static_cast<float>(kG));
  EXPECT_NEAR(lean.hip_Nm, -kG * m.m3_kg * m.s3_m * 0.5, 1e-3);
  EXPECT_LT(lean.ankle_Nm, 0.0);  // CoM ahead of the ankle: plantarflexion torque
}

TEST(LegModel, SuitMassesAreAddedAndTheHatIsShared) {
  const Params p = DefaultParams();
  const LinkModel half = LegModel(p, 0.5F);
  EXPECT_NEAR(half.m1_kg, 6.62 + 1.8, 1e-5);
  EXPECT_NEAR(half.m2_kg, 6.64 + 2.6, 1e-5);
  EXPECT_NEAR(half.m3_kg, 0.5 * (48.0 + 4.4), 1e-5);
  // combined CoM: (6.62 0.25 + 1.8 0.15) / 8.42
  EXPECT_NEAR(half.s1_m, (6.62 * 0.25 + 1.8 * 0.15) / 8.42, 1e-5);
  const LinkModel whole = WholeBodyModel(p);
  EXPECT_NEAR(whole.m1_kg + whole.m2_kg + whole.m3_kg, 2 * 8.42 + 2 * 9.24 + 52.4, 1e-4);
}

TEST(KneeSpring, MatchesTheConventionsFormula) {
  const Params p = DefaultParams();
  // -r (F0 + k r theta) at 90 deg: 0.03 (123.6 + 26480 0.03 pi/2) = 41.14 N m
  EXPECT_NEAR(KneeSpringTorque(p, static_cast<float>(M_PI / 2)), -41.14, 0.01);
  EXPECT_NEAR(KneeSpringTorque(p, 0.1F), -0.03 * (123.6 + 26480 * 0.03 * 0.1), 1e-3);
  EXPECT_EQ(KneeSpringTorque(p, 0.0F), 0.0F);
  EXPECT_EQ(KneeSpringTorque(p, -0.05F), 0.0F);
}

}  // namespace
}  // namespace halemu::fw
