// SPDX-License-Identifier: MIT
// Shoe nodes, accelerometer, hoist, device timing and noise streams as pure models.
#include <gtest/gtest.h>

#include <cmath>

#include "halemu/emu/accelerometer.hpp"
#include "halemu/emu/hoist.hpp"
#include "halemu/emu/noise.hpp"
#include "halemu/emu/sampled_channel.hpp"
#include "halemu/emu/shoe.hpp"

namespace halemu::emu {
namespace {

ShoeParams QuietShoe() {
  ShoeParams p;
  for (auto& pad : p.pads) pad.noise_N = 0.0;
  p.airbag.noise_kg = 0.0;
  return p;
}

TEST(PlantShoe, EachPadReadsOnlyItsOwnForce) {
  ShoeNode shoe(QuietShoe());
  NoiseSource noise(1, device_id::kShoeBase);
  const ShoeMeasurement m = shoe.Measure({0.0, 300.0, 0.0}, noise);
  EXPECT_EQ(m.frf_N[0], 0.0);
  EXPECT_NEAR(m.frf_N[1], 300.0, 1000.0 / 4095 / 2);
  EXPECT_EQ(m.frf_N[2], 0.0);
}

TEST(PlantShoe, FrfIsQuantisedToTheAdcAndSaturates) {
  const FrfSensorParams p;  // 1000 N over 12 bits: 0.2442 N per count
  // 50 N = 204.75 counts -> 205 counts = 205 * 1000 / 4095 N
  EXPECT_DOUBLE_EQ(FrfReading(p, 50.0, 0.0), 205.0 * 1000.0 / 4095.0);
  EXPECT_DOUBLE_EQ(FrfReading(p, 1500.0, 0.0), 1000.0);
  EXPECT_DOUBLE_EQ(FrfReading(p, 999.99, 30.0), 1000.0);
}

TEST(PlantShoe, FrfIsNeverNegativeEvenWithNoise) {
  ShoeParams p;  // default noise 1.5 N
  ShoeNode shoe(p);
  NoiseSource noise(5, device_id::kShoeBase);
  int positive = 0;
  for (int i = 0; i < 2000; ++i) {
    const ShoeMeasurement m = shoe.Measure({0.0, 0.0, 0.0}, noise);
    for (double f : m.frf_N) {
      EXPECT_GE(f, 0.0);
      positive += f > 0.0;
    }
  }
  // half of the noise draws are positive: the pad is noisy, just never below zero
  EXPECT_GT(positive, 1000);
  // a negative true force (cannot happen on a floor) reads zero too
  EXPECT_EQ(FrfReading(FrfSensorParams{}, -50.0, 0.0), 0.0);
}

TEST(PlantShoe, AirBagIsSlowFirstOrderInKilograms) {
  ShoeParams p = QuietShoe();
  p.airbag.resolution_kg = 1e-3;
  ShoeNode shoe(p);
  NoiseSource noise(1, device_id::kShoeBase);
  shoe.Step(1e-3, 0.0);  // starts at its load: empty
  // 600 N step; after one time constant (0.5 s) 63.2 % of 600 / 9.81 = 61.162 kg
  for (int k = 0; k < 500; ++k) shoe.Step(1e-3, 600.0);
  EXPECT_NEAR(shoe.AirBagTrueKg(), 61.162 * (1.0 - std::exp(-1.0)), 0.01);
  EXPECT_NEAR(shoe.Measure({0, 0, 0}, noise).airbag_kg, 38.66, 0.01);
}

TEST(PlantAccelerometer, SpecificForceUprightAndPitchedAtRest) {
  const double g = 9.81;
  const Eigen::Vector3d up = SpecificForce(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), g);
  EXPECT_NEAR(up.x(), 0.0, 1e-12);
  EXPECT_NEAR(up.z(), g, 1e-12);
  // trunk pitched forward by phi (rotation about +y): (-g sin phi, 0, g cos phi)
  const double phi = 0.4;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d f = SpecificForce(R, Eigen::Vector3d::Zero(), g);
  EXPECT_NEAR(f.x(), -g * std::sin(phi), 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.z(), g * std::cos(phi), 1e-12);
  EXPECT_NEAR(std::atan2(-f.x(), f.z()), phi, 1e-12);
}

TEST(PlantAccelerometer, FreeFallReadsZeroAndRangeClamps) {
  AccelParams p;
  p.noise_mps2 = 0.0;
  p.bandwidth_Hz = 2000.0;
  Accelerometer acc(p);
  NoiseSource noise(1, device_id::kAccelerometer);
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  // falling: v_z decreases by g dt every step
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int k = 0; k < 200; ++k) {
    acc.Step(1e-3, X, v, Eigen::Vector3d::Zero());
    v.z() -= 9.81e-3;
  }
  const double lsb = 2.0 * p.range_mps2 / 4095.0;
  EXPECT_NEAR(acc.Measure(noise).specific_force_mps2[2], 0.0, lsb);
  // 10 g upward: clamps at +4 g
  Accelerometer hard(p);
  v.setZero();
  for (int k = 0; k < 200; ++k) {
    hard.Step(1e-3, X, v, Eigen::Vector3d::Zero());
    v.z() += 98.1e-3;
  }
  EXPECT_NEAR(hard.Measure(noise).specific_force_mps2[2], p.range_mps2, lsb);
}

TEST(PlantAccelerometer, BiasAddsAndNoiseHasItsSpread) {
  AccelParams p;
  p.bias_mps2 = Eigen::Vector3d(0.5, 0.0, -0.2);
  p.noise_mps2 = 0.1;
  Accelerometer acc(p);
  NoiseSource noise(9, device_id::kAccelerometer);
  acc.Step(1e-3, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  double sum_x = 0, sum2_x = 0, sum_z = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const auto f = acc.Measure(noise).specific_force_mps2;
    sum_x += f[0];
    sum2_x += f[0] * f[0];
    sum_z += f[2];
  }
  EXPECT_NEAR(sum_x / n, 0.5, 0.005);
  EXPECT_NEAR(sum_z / n, 9.81 - 0.2, 0.005);
  const double lsb = 2.0 * p.range_mps2 / 4095.0;
  EXPECT_NEAR(std::sqrt(sum2_x / n - (sum_x / n) * (sum_x / n)),
              std::sqrt(0.01 + lsb * lsb / 12.0), 0.005);
}

TEST(PlantHoist, SlackSeatedAndStandingTautBelowTheSeat) {
  const HoistParams p;  // anchor (-0.2, 2.2), engages 0.4 m below: rest length 1.8 m
  const Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  // seated pelvis ~(-0.40, 0.55), standing ~(0.0, 0.95): slack
  EXPECT_EQ(HoistSling(p, {-0.40, 0.0, 0.55}, rest).tension_N, 0.0);
  EXPECT_EQ(HoistSling(p, {0.0, 0.0, 0.95}, rest).tension_N, 0.0);
  // straight below at 0.35 m: 0.05 m stretch x 2e4 N/m = 1000 N, pulling up
  const HoistForce f = HoistSling(p, {-0.2, 0.0, 0.35}, rest);
  EXPECT_NEAR(f.tension_N, 1000.0, 1e-9);
  EXPECT_NEAR(f.force_W.z(), 1000.0, 1e-9);
  EXPECT_NEAR(f.force_W.x(), 0.0, 1e-9);
  // falling at 0.5 m/s adds damping 1e3 x 0.5; rising fast never pushes
  EXPECT_NEAR(HoistSling(p, {-0.2, 0.0, 0.35}, {0, 0, -0.5}).tension_N, 1500.0, 1e-9);
  EXPECT_EQ(HoistSling(p, {-0.2, 0.0, 0.35}, {0, 0, 2.0}).tension_N, 0.0);
}

struct Sample {
  uint64_t t_us = 0;
  uint32_t seq = 0;
  int value = 0;
};

TEST(PlantSampledChannel, SampleTakenAtTIsAvailableAtTPlusLatency) {
  SampledChannel<Sample> ch({1000, 1500, 0});
  EXPECT_TRUE(ch.Due(0));
  ch.Push(0, {0, 0, 7});
  EXPECT_FALSE(ch.Due(999));
  EXPECT_TRUE(ch.Due(1000));
  ch.Push(1000, {0, 0, 8});
  ch.Deliver(1499);
  EXPECT_FALSE(ch.HasSample());
  ch.Deliver(1500);
  ASSERT_TRUE(ch.HasSample());
  EXPECT_EQ(ch.Latest().value, 7);
  EXPECT_EQ(ch.Latest().t_us, 0u);
  EXPECT_EQ(ch.Latest().seq, 1u);
  ch.Push(2000, {0, 0, 9});
  ch.Deliver(3600);
  EXPECT_EQ(ch.Latest().value, 9);
  EXPECT_EQ(ch.Latest().t_us, 2000u);
  EXPECT_EQ(ch.Latest().seq, 3u);
}

TEST(PlantNoise, SameSeedSameStreamDifferentIdOrSeedDifferent) {
  NoiseSource a(42, 1), b(42, 1), c(42, 2), d(43, 1);
  for (int i = 0; i < 100; ++i) {
    const double x = a.Gaussian(1.0);
    EXPECT_EQ(x, b.Gaussian(1.0));
    if (i == 0) {
      EXPECT_NE(x, c.Gaussian(1.0));
      EXPECT_NE(x, d.Gaussian(1.0));
    }
  }
}

TEST(PlantNoise, GaussianHasUnitSpreadAndZeroMean) {
  NoiseSource n(1, 1);
  double sum = 0, sum2 = 0;
  const int count = 50000;
  for (int i = 0; i < count; ++i) {
    const double x = n.Gaussian(2.0);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / count, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(sum2 / count), 2.0, 0.03);
}

}  // namespace
}  // namespace halemu::emu
