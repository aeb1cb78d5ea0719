// SPDX-License-Identifier: MIT
// The body description: generated URDF, loader errors, de Leva proportions, suit masses,
// conventions of the joint axes, pad layout and the posture helpers, each against a hand
// calculation from the published tables (not against the code's own constants).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "halemu/emu/body.hpp"

namespace halemu::emu {
namespace {

constexpr double kDeg = kPi / 180.0;

BodyModel DefaultModel() { return LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()), "default"); }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Expects LoadBodyModel to throw a runtime_error whose message contains every fragment.
void ExpectLoadError(const std::string& urdf, const std::vector<std::string>& fragments) {
  try {
    LoadBodyModel(urdf, "broken.urdf");
    ADD_FAILURE() << "no error for a broken URDF";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("broken.urdf"), std::string::npos) << msg;
    for (const std::string& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
  }
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the URDF";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(PhysicsBody, CheckedInTrialPatientUrdfIsTheGeneratedOne) {
  // GIVEN the checked-in world file WHEN compared with the generator THEN identical
  const std::string checked_in = ReadFile(HALEMU_BODY_URDF);
  ASSERT_FALSE(checked_in.empty()) << HALEMU_BODY_URDF;
  EXPECT_EQ(checked_in, BuildBodyUrdf(DefaultBodyParams()))
      << "regenerate: build/emulator/physics/write_body_urdf > worlds/body/trial-patient.urdf";
}

TEST(PhysicsBody, MassesSumToWearerPlusSuit) {
  const BodyModel model = DefaultModel();
  // suit by hand: waist 1.5 + box 3.0, per leg hip 1.5 + thigh frame 1.0 + knee 1.2 +
  // shank frame 0.8 + ankle 0.5 + foot plate 0.7
  const double suit = 4.5 + 2.0 * (2.5 + 2.0 + 1.2);
  EXPECT_NEAR(SuitMass(DefaultBodyParams()), suit, 1e-12);
  EXPECT_NEAR(model.TotalMass(), 68.0 + suit, 1e-9);
  const BodyModel tall = LoadBodyModel(BuildBodyUrdf(WearerBodyParams(1.85, 92.0)), "tall");
  EXPECT_NEAR(tall.TotalMass(), 92.0 + suit, 1e-9);
}

TEST(PhysicsBody, SegmentMassesAndComFollowDeLeva) {
  const BodyParams p = DefaultBodyParams();
  const BodyModel model = DefaultModel();
  const double m = 68.0;
  const double lt = 0.245 * 1.60;  // Winter thigh length
  const double ls = 0.246 * 1.60;
  // de Leva 1996 Table 4 (males): thigh 14.16 %, shank 4.33 %, foot 1.37 %, CoM 40.95 %,
  // 44.59 % from the proximal joint; suit parts add their box masses
  const Link& thigh = model.links[model.FindLink("thigh_l")];
  const Link& shank = model.links[model.FindLink("shank_r")];
  const Link& foot = model.links[model.FindLink("foot_l")];
  EXPECT_NEAR(thigh.mass_kg, 0.1416 * m + 2.5, 1e-9);
  EXPECT_NEAR(shank.mass_kg, 0.0433 * m + 2.0, 1e-9);
  EXPECT_NEAR(foot.mass_kg, 0.0137 * m + 1.2, 1e-9);
  // thigh CoM: human at -0.4095 lt, hip unit at the joint (1.5 kg), frame at -lt/2 (1.0 kg)
  const double thigh_com = (0.1416 * m * -0.4095 * lt + 1.0 * -0.5 * lt) / (0.1416 * m + 2.5);
  EXPECT_NEAR(thigh.com_m.z(), thigh_com, 1e-9);
  const double shank_com = (0.0433 * m * -0.4459 * ls + 0.8 * -0.5 * ls) / (0.0433 * m + 2.0);
  EXPECT_NEAR(shank.com_m.z(), shank_com, 1e-9);
  // thigh sagittal inertia about the lumped CoM: human r = 32.9 % of length, boxes
  const double mh = 0.1416 * m;
  const double human_i = mh * std::pow(0.329 * lt, 2) + mh * std::pow(-0.4095 * lt - thigh_com, 2);
  const double hip_unit_i = 1.5 / 12 * (0.1 * 0.1 + 0.1 * 0.1) + 1.5 * thigh_com * thigh_com;
  const double frame_i =
      1.0 / 12 * (0.04 * 0.04 + std::pow(0.8 * lt, 2)) + 1.0 * std::pow(-0.5 * lt - thigh_com, 2);
  EXPECT_NEAR(thigh.inertia_kgm2(1, 1), human_i + hip_unit_i + frame_i, 1e-9);
  // the root carries everything above the hips: 100 % - 2 x (14.16 + 4.33 + 1.37) %
  const Link& pelvis = model.links[0];
  EXPECT_NEAR(pelvis.mass_kg, (1.0 - 2 * (0.1416 + 0.0433 + 0.0137)) * m + 4.5, 1e-9);
  EXPECT_NEAR(pelvis.mass_kg - 4.5, 40.99, 0.01);  // the spec's "~41 kg above the hips"
  // segment lengths appear as joint offsets
  EXPECT_NEAR(shank.joint_origin.translation().z(), -lt, 1e-12);
  EXPECT_NEAR(foot.joint_origin.translation().z(), -ls, 1e-12);
  EXPECT_NEAR(p.foot_length_m, 0.24, 1e-12);
}

TEST(PhysicsBody, JointsIndexedAndSignedByTheConventions) {
  const BodyModel model = DefaultModel();
  const char* names[kNumJoints] = {"thigh_l", "shank_l", "foot_l", "thigh_r", "shank_r", "foot_r"};
  for (int j = 0; j < kNumJoints; ++j) {
    const Link& l = model.links[model.FindLink(names[j])];
    EXPECT_EQ(l.joint_index, j) << names[j];
    EXPECT_TRUE(l.revolute);
    EXPECT_LT(model.FindLink(model.links[l.parent].name), model.FindLink(names[j]));
  }
  EXPECT_EQ(model.FindLink("nope"), -1);
  // from upright: hip flexion brings the knee forward, knee flexion brings the ankle back,
  // ankle dorsiflexion lifts the toe pad; left leg on +y
  const Environment env;
  const BodyState upright = StandingState(model, env);
  auto pose = [&](const BodyState& s, const char* link) {
    return ForwardKinematics(model, s)[model.FindLink(link)];
  };
  BodyState s = upright;
  s.q_rad[0] = 0.3;
  EXPECT_GT(pose(s, "shank_l").translation().x(), pose(upright, "shank_l").translation().x() + 0.1);
  s = upright;
  s.q_rad[1] = 0.3;
  EXPECT_LT(pose(s, "foot_l").translation().x(), pose(upright, "foot_l").translation().x() - 0.1);
  s = upright;
  s.q_rad[2] = 0.3;
  const Eigen::Vector3d toe(0.18, 0.0, -0.0774 + 0.012);
  EXPECT_GT((pose(s, "foot_l") * toe).z(), (pose(upright, "foot_l") * toe).z() + 0.03);
  EXPECT_NEAR(pose(upright, "thigh_l").translation().y(), 0.055 * 1.6, 1e-12);
  EXPECT_NEAR(pose(upright, "thigh_r").translation().y(), -0.055 * 1.6, 1e-12);
  // the anatomical end stops travel as limits
  const Link& knee = model.links[model.FindLink("shank_l")];
  EXPECT_NEAR(knee.lower_rad, -5 * kDeg, 1e-9);
  EXPECT_NEAR(knee.upper_rad, 135 * kDeg, 1e-9);
}

TEST(PhysicsBody, PadsSitAtTheFrfPositionsAndScaleWithTheFoot) {
  for (double height : {1.60, 1.80}) {
    const BodyModel model = LoadBodyModel(BuildBodyUrdf(WearerBodyParams(height, 70.0)), "pads");
    const double scale = 0.15 * height / 0.24;
    const double sole = -(0.039 * height + 0.015);
    int pads = 0;
    for (int side = 0; side < 2; ++side) {
      const Link& foot = model.links[model.FindLink(side == 0 ? "foot_l" : "foot_r")];
      for (const Collider& c : foot.colliders) {
        if (c.role != ContactRole::kPad) continue;
        ++pads;
        EXPECT_EQ(c.pad_index / 3, side);
        const double x[3] = {0.18, 0.13, -0.05};  // toe, ball, heel for the 0.24 m foot
        EXPECT_NEAR(c.position_m.x(), x[c.pad_index % 3] * scale, 1e-9);
        EXPECT_NEAR(c.position_m.z() - c.radius_m, sole, 1e-9);  // sphere bottom = sole
      }
    }
    EXPECT_EQ(pads, 6);
  }
}

TEST(PhysicsBody, CollidersCarryTheirRoles) {
  const BodyModel model = DefaultModel();
  int seat = 0;
  int other = 0;
  for (const Link& l : model.links) {
    for (const Collider& c : l.colliders) {
      if (c.role == ContactRole::kSeat) {
        ++seat;
        EXPECT_TRUE(l.name == "thigh_l" || l.name == "thigh_r") << l.name;
      }
      if (c.role == ContactRole::kOther) ++other;
      if (c.role != ContactRole::kPad) {
        EXPECT_EQ(c.pad_index, -1);
      }
    }
  }
  EXPECT_EQ(seat, 4);   // buttock + mid thigh, per side
  EXPECT_EQ(other, 5);  // trunk, head, control box, two knees
  // the control box (a suit link) is lumped into the pelvis with its box
  bool box = false;
  for (const Collider& c : model.links[0].colliders) {
    box = box || (c.shape == Collider::Shape::kBox && std::fabs(c.position_m.x() + 0.15) < 1e-12);
  }
  EXPECT_TRUE(box);
}

TEST(PhysicsBody, MalformedUrdfNamesTheElement) {
  const std::string good = BuildBodyUrdf(DefaultBodyParams());
  ExpectLoadError("<robot name=\"x\"><link name=\"a\"", {"parse"});
  ExpectLoadError(Replace(good, "<joint name=\"knee_r\"", "<joint name=\"knee_x\""), {"knee_r"});
  ExpectLoadError(Replace(good, "name=\"pad_ball_l\"", "name=\"pad_middle_l\""), {"pad_middle_l"});
  ExpectLoadError(Replace(good, "name=\"pad_ball_r\"", "name=\"knob_r\""), {"pad_ball_r"});
  ExpectLoadError(Replace(good, "<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"1 0 0\"/>"),
                  {"hip_l", "axis"});
  ExpectLoadError(
      Replace(good, "<sphere radius=\"0.128\"/>", "<cylinder radius=\"0.1\" length=\"0.2\"/>"),
      {"trunk", "sphere"});
  ExpectLoadError(Replace(good, "<joint name=\"ankle_l\" type=\"revolute\">",
                          "<joint name=\"ankle_l\" type=\"continuous\">"),
                  {"ankle_l", "revolute"});
  ExpectLoadError(Replace(good, "<mass value=\"40.9904\"/>", "<mass value=\"abc\"/>"),
                  {"pelvis", "mass"});
  // a urdfdom-level failure (a link without a name) still names what failed
  ExpectLoadError(Replace(good, "<link name=\"shank_l\">", "<link>"), {"link"});
  try {
    LoadBodyModelFile("/nonexistent/body.urdf");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/body.urdf"), std::string::npos);
  }
}

TEST(PhysicsBody, BadParametersNameTheField) {
  EXPECT_THROW(WearerBodyParams(3.0, 68.0), std::invalid_argument);
  BodyParams p = DefaultBodyParams();
  p.pad_radius_m = -1.0;
  try {
    BuildBodyUrdf(p);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pad_radius_m"), std::string::npos) << e.what();
  }
}

TEST(PhysicsBody, StandingPutsThePadsOnTheFloor) {
  const BodyModel model = DefaultModel();
  Environment env;
  env.floor_z_m = 0.1;
  const BodyState s = StandingState(model, env, 0.2);
  // hand: hip above the floor = sole-to-ankle + shank + thigh
  EXPECT_NEAR(s.root_z_m, 0.1 + (0.039 * 1.6 + 0.015) + 0.246 * 1.6 + 0.245 * 1.6, 1e-9);
  EXPECT_NEAR(s.root_x_m, 0.2, 1e-12);
  EXPECT_NEAR(s.root_pitch_rad, 0.0, 1e-12);
}

TEST(PhysicsBody, SeatedRestsOnTheSeatWithFeetFlat) {
  const BodyModel model = DefaultModel();
  const Environment env;
  const BodyState s = SeatedState(model, env);
  const std::vector<Eigen::Isometry3d> poses = ForwardKinematics(model, s);
  // trunk upright, knee 90, hip = knee - ankle, both feet level
  EXPECT_NEAR(s.root_pitch_rad, 0.0, 1e-9);
  EXPECT_NEAR(s.q_rad[1], kPi / 2, 1e-12);
  EXPECT_NEAR(s.q_rad[0], kPi / 2 - s.q_rad[2], 1e-12);
  EXPECT_GT(s.q_rad[2], 5 * kDeg);
  EXPECT_LT(s.q_rad[2], 20 * kDeg);
  for (const char* foot : {"foot_l", "foot_r"}) {
    const Eigen::Matrix3d r = poses[model.FindLink(foot)].linear();
    EXPECT_NEAR(std::atan2(r(0, 2), r(0, 0)), 0.0, 1e-9);
  }
  // the lowest seat sphere touches the seat top (0.45 m), over the seat
  double lowest = 1e9;
  for (const char* thigh : {"thigh_l", "thigh_r"}) {
    const int i = model.FindLink(thigh);
    for (const Collider& c : model.links[i].colliders) {
      if (c.role == ContactRole::kSeat) {
        lowest = std::min(lowest, (poses[i] * c.position_m).z() - c.radius_m);
      }
    }
  }
  EXPECT_NEAR(lowest, 0.45, 1e-6);
  // hand check of the hip height: ankle + shank cos(a) + thigh sin(a) for knee 90
  const double a = s.q_rad[2];
  EXPECT_NEAR(s.root_z_m, 0.0774 + 0.3936 * std::cos(a) + 0.392 * std::sin(a), 1e-9);
  Environment no_chair;
  no_chair.chair_present = false;
  EXPECT_THROW(SeatedState(model, no_chair), std::invalid_argument);
}

}  // namespace
}  // namespace halemu::emu
