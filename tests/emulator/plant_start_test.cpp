// SPDX-License-Identifier: MIT
// The start builder (SeatedState) over the perturbed starts of `halemu compare --runs N` and
// over seat positions: every start inside the format's ranges is built with the body resting
// on the seat (no seat collider inside the seat block, one touching it, one over the seat),
// and the body then rests: checked against the seat block's geometry, not a recorded value.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "halemu/emu/perturbation.hpp"
#include "halemu/emu/body.hpp"
#include "halemu/emu/plant.hpp"

namespace halemu::emu {
namespace {

/// Smallest distance of a seat sphere from the seat block (x-z rectangle), m, negative inside.
double SeatClearance(const Plant& plant, const BodyState& state) {
  const BodyModel& model = plant.Body();
  const Environment& env = plant.GetEnvironment();
  const auto poses = ForwardKinematics(model, state);
  double best = 1e9;
  for (size_t i = 0; i < model.links.size(); ++i) {
    for (const Collider& c : model.links[i].colliders) {
      if (c.role != ContactRole::kSeat) continue;
      const Eigen::Vector3d p = poses[i] * c.position_m;
      const double x_lo = env.seat_center_m.x() - env.seat_half_extents_m.x();
      const double x_hi = env.seat_center_m.x() + env.seat_half_extents_m.x();
      const double z_hi = env.seat_center_m.z() + env.seat_half_extents_m.z();
      const double dx = std::max({x_lo - p.x(), p.x() - x_hi, 0.0});
      const double dz = p.z() - z_hi;
      const double d = (dz >= 0.0 ? std::hypot(dx, dz) : (dx > 0.0 ? dx : dz)) - c.radius_m;
      best = std::min(best, d);
    }
  }
  return best;
}

TEST(StartBuilder, EveryPerturbedStartOfEveryShippedWorldIsBuiltOnTheSeat) {
  const std::string dir = HALEMU_WORLDS_DIR;
  for (const char* world : {"clinical-trial", "sit-to-stand", "stand-to-sit", "reach-forward"}) {
    const Scenario base = LoadScenario(dir + "/" + world + ".yaml");
    for (uint64_t k = 0; k <= 20; ++k) {
      Scenario sc = base;
      sc.start.settle_s = 0.0;
      PerturbScenario(&sc, sc.seed, k);
      SCOPED_TRACE(std::string(world) + " repetition " + std::to_string(k));
      // builds (SeatedState throws std::invalid_argument otherwise)
      ASSERT_NO_THROW({ Plant plant(sc, "bullet"); });
      if (sc.start.posture != StartSpec::Posture::kSeated) continue;
      Plant plant(sc, "bullet");
      const BodyState s = SeatedState(plant.Body(), plant.GetEnvironment(), sc.start.knee_rad,
                                      sc.start.trunk_rad, 0.0);
      EXPECT_NEAR(SeatClearance(plant, s), 0.0, 1e-6);  // touching, not inside, not above
    }
  }
}

TEST(StartBuilder, AThighOverhangingTheFrontEdgeRestsOnItInsteadOfFailing) {
  // knee 92 deg tips the thighs' front spheres below the buttocks: the lowest seat point is
  // in front of the front edge (-0.08 m); the seated body rests on the edge and the seat
  Scenario sc = ParseScenario(
      "start: {posture: seated, knee_deg: 92, settle_s: 0}\nchair: {front_edge_x_m: -0.08}\n",
      "plant_start_test");
  Plant plant(sc, "bullet");
  const BodyState s =
      SeatedState(plant.Body(), plant.GetEnvironment(), sc.start.knee_rad, sc.start.trunk_rad, 0.0);
  EXPECT_NEAR(SeatClearance(plant, s), 0.0, 1e-6);
}

TEST(StartBuilder, ASeatEntirelyBehindHimIsAClearError) {
  // the seat's front edge 0.5 m behind the ankles: nothing of him is over it
  Scenario sc = ParseScenario(
      "start: {posture: seated, settle_s: 0}\nchair: {front_edge_x_m: -0.5, depth_m: 0.2}\n",
      "plant_start_test");
  try {
    Plant plant(sc, "bullet");
    FAIL() << "built a seated start with no seat under him";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SeatedState"), std::string::npos) << e.what();
  }
}

TEST(StartBuilder, ATallChairAndAForwardSeatSeatHimWithTheNearestKneeAngle) {
  // a 1.67 m, 86 kg wearer on a chair at 110 % of his lower leg, the seat 2.4 cm back: at
  // the knee angle asked for (93 deg) all of him is in front of the seat; the builder seats
  // him with the nearest knee angle that puts him on it, resting on it
  Scenario sc = ParseScenario(
      "wearer: {height_m: 1.674, mass_kg: 85.8}\n"
      "chair: {height_m: 0.515, front_edge_x_m: -0.104}\n"
      "start: {posture: seated, knee_deg: 93.3, settle_s: 0}\n",
      "plant_start_test");
  Plant plant(sc, "bullet");
  const BodyState s = SeatedState(plant.Body(), plant.GetEnvironment(), sc.start.knee_rad,
                                  sc.start.trunk_rad, 0.0);
  EXPECT_NEAR(SeatClearance(plant, s), 0.0, 1e-6);
  EXPECT_GT(std::abs(s.q_rad[1] - sc.start.knee_rad), 0.5 * M_PI / 180.0);  // moved
  EXPECT_LT(std::abs(s.q_rad[1] - sc.start.knee_rad), 30.0 * M_PI / 180.0);
}

}  // namespace
}  // namespace halemu::emu
