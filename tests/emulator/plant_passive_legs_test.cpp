// SPDX-License-Identifier: MIT
// The paralysed legs and the knee spring against hand-computed values of their formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/passive_legs.hpp"

namespace halemu::emu {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Riener & Edrich at all angles zero (their degrees):
//   hip   = e^1.4655 - e^1.3403 + 8.072 = 4.32955 - 3.82016 + 8.072 = 8.58152
//   knee  = e^1.8 - e^-3.971 - 4.820 + e^2.22 = 6.04965 - 0.01886 - 4.820 + 9.20733 = 10.41812
//   ankle = e^2.1016 - e^-7.9763 - 1.792 = 8.17725 - 0.00034 - 1.792 = 6.38690 (plantarflexion)
TEST(PlantPassiveLegs, RienerEdrichAtZeroMatchesHandValues) {
  const LegArray m = RienerEdrichMoments({0.0, 0.0, 0.0});
  EXPECT_NEAR(m[0], 8.58152, 1e-4);
  EXPECT_NEAR(m[1], 10.41812, 1e-4);
  // their plantarflexion moment is a negative (plantarflexing) torque in our convention
  EXPECT_NEAR(m[2], -6.38690, 1e-4);
}

// Seated-like posture hip 90, knee 90, ankle 10 deg dorsiflexion (their phi_A = -10):
//   hip   = e^(1.4655-0.306-6.75) - e^(1.3403-2.034+2.745) + 8.072
//         = e^-5.5905 - e^2.0513 + 8.072 = 0.00373 - 7.77777 + 8.072 = 0.29773
//   knee  = e^(1.8+0.46-3.168+1.953) - e^(-3.971+0.004+4.455-1.152) - 4.82 + e^(2.22-13.5)
//         = e^1.045 - e^-0.664 - 4.82 + e^-11.28 = 2.84339 - 0.51479 - 4.82 + 0.00001 = -2.49138
//   ankle = e^(2.1016+0.843-1.584) - e^(-7.9763-1.949+0.072) - 1.792
//         = e^1.3606 - e^-9.8533 - 1.792 = 3.89839 - 0.00005 - 1.792 = 2.10648
TEST(PlantPassiveLegs, RienerEdrichSeatedMatchesHandValuesAndAnkleSign) {
  const LegArray m = RienerEdrichMoments({90 * kDeg, 90 * kDeg, 10 * kDeg});
  EXPECT_NEAR(m[0], 0.29773, 1e-4);
  EXPECT_NEAR(m[1], -2.49138, 1e-4);
  EXPECT_NEAR(m[2], -2.10648, 1e-4);
}

// Another point, hand values from the same formulas: hip 30, knee 60, ankle 20 deg
// plantarflexion (ours -20): hip 5.98625, knee -4.50785, ankle (theirs) -1.28269.
TEST(PlantPassiveLegs, RienerEdrichPlantarflexedMatchesHandValues) {
  const LegArray m = RienerEdrichMoments({30 * kDeg, 60 * kDeg, -20 * kDeg});
  EXPECT_NEAR(m[0], 5.98625, 1e-4);
  EXPECT_NEAR(m[1], -4.50785, 1e-4);
  EXPECT_NEAR(m[2], 1.28269, 1e-4);
}

TEST(PlantPassiveLegs, ElasticMomentsResistLargeExcursions) {
  // deep dorsiflexion is resisted by a plantarflexing (negative) torque, deep
  // plantarflexion by a dorsiflexing one; deep hip/knee flexion by extension torques
  EXPECT_LT(RienerEdrichMoments({0.0, 0.0, 20 * kDeg})[2], -20.0);
  EXPECT_GT(RienerEdrichMoments({0.0, 0.0, -35 * kDeg})[2], 0.0);
  EXPECT_LT(RienerEdrichMoments({110 * kDeg, 0.0, 0.0})[0], -20.0);
  EXPECT_LT(RienerEdrichMoments({0.0, 120 * kDeg, 0.0})[1], -5.0);
  // hyperextension of the knee is resisted by flexion
  EXPECT_GT(RienerEdrichMoments({0.0, -5 * kDeg, 0.0})[1], 15.0);
}

TEST(PlantPassiveLegs, KneeSpringMatchesConventionFormula) {
  const KneeSpringParams spring;
  // theta = 90 deg: -0.03 (123.6 + 26480 * 0.03 * 1.570796) = -0.03 * 1371.4406 = -41.1432
  EXPECT_NEAR(KneeSpringTorque(spring, M_PI / 2), -41.1432, 1e-3);
  // theta = 0.5 rad: -0.03 (123.6 + 397.2) = -15.624
  EXPECT_NEAR(KneeSpringTorque(spring, 0.5), -15.624, 1e-9);
  // extension only: nothing at or beyond straight
  EXPECT_EQ(KneeSpringTorque(spring, 0.0), 0.0);
  EXPECT_EQ(KneeSpringTorque(spring, -0.1), 0.0);
  KneeSpringParams none;
  none.present = false;
  EXPECT_EQ(KneeSpringTorque(none, 1.0), 0.0);
}

TEST(PlantPassiveLegs, EndStopIsUnilateralStiffAndDamped) {
  const double lo = -0.1, hi = 2.0, k = 300.0, d = 3.0;
  EXPECT_EQ(EndStopTorque(1.0, 5.0, lo, hi, k, d), 0.0);
  // 0.05 rad past the upper stop moving further in at 1 rad/s: -300*0.05 - 3*1 = -18
  EXPECT_NEAR(EndStopTorque(2.05, 1.0, lo, hi, k, d), -18.0, 1e-12);
  // leaving fast: the damping would pull it back in; the stop never pulls
  EXPECT_EQ(EndStopTorque(2.01, -5.0, lo, hi, k, d), 0.0);
  // lower stop mirrored: 0.02 past, moving further at -2 rad/s: 300*0.02 + 6 = 12
  EXPECT_NEAR(EndStopTorque(-0.12, -2.0, lo, hi, k, d), 12.0, 1e-12);
}

TEST(PlantPassiveLegs, LegTorquesSumTheirParts) {
  PassiveLegParams legs;
  const KneeSpringParams spring;
  const LegArray q{0.3, 1.2, 0.1};
  const LegArray qd{1.0, -2.0, 0.5};
  const auto t = PassiveLegTorques(legs, spring, q, qd, -20.0);
  // damping: -b qd per joint
  EXPECT_NEAR(t[0].damping_Nm, -0.5, 1e-12);
  EXPECT_NEAR(t[1].damping_Nm, 0.8, 1e-12);
  EXPECT_NEAR(t[2].damping_Nm, -0.15, 1e-12);
  // inside the stops, spring at 1.2 rad: -0.03 (123.6 + 26480*0.03*1.2) = -32.3064
  for (int j = 0; j < 3; ++j) EXPECT_EQ(t[j].stop_Nm, 0.0);
  EXPECT_NEAR(t[1].spring_Nm, -32.3064, 1e-9);
  EXPECT_EQ(t[1].spasm_Nm, -20.0);
  EXPECT_EQ(t[0].spring_Nm, 0.0);
  const LegArray e = RienerEdrichMoments(q);
  EXPECT_NEAR(t[1].Total(), e[1] + 0.8 - 32.3064 - 20.0, 1e-9);
}

TEST(PlantPassiveLegs, FormulaInputIsClampedToItsFittedRange) {
  PassiveLegParams legs;
  const KneeSpringParams no_spring{false, 0, 0, 0.03};
  // far past the knee's fitted range the elastic part stays at its edge value
  const auto edge = PassiveLegTorques(legs, no_spring, {0, legs.formula_lower_rad[1], 0}, {0, 0, 0}, 0);
  const auto past = PassiveLegTorques(legs, no_spring, {0, -0.5, 0}, {0, 0, 0}, 0);
  EXPECT_DOUBLE_EQ(past[1].elastic_Nm, edge[1].elastic_Nm);
  // and the end stop takes over there: -0.5 is 0.413 rad past -5 deg
  EXPECT_NEAR(past[1].stop_Nm, 300.0 * (0.5 - 0.087), 1e-9);
}

TEST(PlantPassiveLegs, SpasmBurstsActOnTheirSideInTheirWindow) {
  const std::vector<SpasmBurst> bursts{{1.0, 0.5, -25.0, 0}, {1.2, 1.0, 15.0, 2}};
  EXPECT_EQ(SpasmTorque(bursts, 0, 0.99), 0.0);
  EXPECT_EQ(SpasmTorque(bursts, 0, 1.0), -25.0);
  EXPECT_EQ(SpasmTorque(bursts, 0, 1.3), -10.0);
  EXPECT_EQ(SpasmTorque(bursts, 1, 1.3), 15.0);
  EXPECT_EQ(SpasmTorque(bursts, 0, 1.5), 15.0);
  EXPECT_EQ(SpasmTorque(bursts, 1, 2.2), 0.0);
}

TEST(PlantPassiveLegs, RandomSpasmsAreSeededAndWithinRanges) {
  RandomSpasmParams p;
  p.rate_per_min = 30.0;
  NoiseSource a(7, device_id::kSpasmGenerator), b(7, device_id::kSpasmGenerator),
      c(8, device_id::kSpasmGenerator);
  const auto sa = DrawSpasms(p, 600.0, a);
  const auto sb = DrawSpasms(p, 600.0, b);
  const auto sc = DrawSpasms(p, 600.0, c);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) EXPECT_EQ(sa[i].onset_s, sb[i].onset_s);
  ASSERT_FALSE(sc.empty());
  EXPECT_NE(sa[0].onset_s, sc[0].onset_s);
  // Poisson: 300 expected in 10 min; 5 sigma is ~87
  EXPECT_NEAR(static_cast<double>(sa.size()), 300.0, 87.0);
  for (const auto& s : sa) {
    EXPECT_LE(s.torque_Nm, -10.0);
    EXPECT_GE(s.torque_Nm, -40.0);
    EXPECT_GE(s.duration_s, 0.2);
    EXPECT_LE(s.duration_s, 1.0);
    EXPECT_TRUE(s.side == 0 || s.side == 1);
  }
}

}  // namespace
}  // namespace halemu::emu
