// SPDX-License-Identifier: MIT
// The 3-D wearer (issue 18, first slice): its description (the shipped URDF is the
// generator's output; masses are de Leva's plus the suit's; the joints and their laws), and
// its physics on the engines with a floating root, against statics: standing with the
// sagittal joints held, the feet carry m g; the M-L COP from the pad forces lies between the
// feet where the CoM is; a sideways push moves the COP by F h / W, loads the pushed side's
// foot, and the hip ab/adduction law's moment equals what the pad forces and gravity put on
// the leg about that axis. Figures: docs/model.md, "The 3-D body".
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <utility>
#include <string>

#include "halemu/emu/body.hpp"
#include "halemu/emu/body3d.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;

const BodyModel& Model3d() {
  static const BodyModel model =
      LoadBody3dModel(BuildBody3dUrdf(WearerBody3dParams(1.60, 68.0)), "generated");
  return model;
}

TEST(Body3dModelTest, ShippedUrdfIsTheGeneratorsOutput) {
  std::ifstream in(HALEMU_BODY3D_URDF);
  ASSERT_TRUE(in) << HALEMU_BODY3D_URDF;
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), BuildBody3dUrdf(WearerBody3dParams(1.60, 68.0)))
      << "regenerate: build/emulator/physics/write_body_urdf --3d > worlds/body/trial-patient-3d.urdf";
}

TEST(Body3dModelTest, MassIsDeLevaPlusTheSuit) {
  const Body3dParams p = WearerBody3dParams(1.60, 68.0);
  // de Leva fractions of the segments the model has: trunk, head, 2 x (thigh, shank, foot,
  // upper arm, forearm, hand)
  const double fractions = 0.4346 + 0.0694 +
                           2.0 * (0.1416 + 0.0433 + 0.0137 + 0.0271 + 0.0162 + 0.0061);
  const double expected = fractions * 68.0 + SuitMass(p.base) + 2.0 * p.hip_hinge_mass_kg;
  EXPECT_NEAR(Model3d().TotalMass(), expected, 1e-9);
  // the planar body lumps the same person and suit (no hinge)
  const BodyModel planar = LoadBodyModel(BuildBodyUrdf(p.base), "planar");
  EXPECT_NEAR(Model3d().TotalMass() - 2.0 * p.hip_hinge_mass_kg, planar.TotalMass(), 1e-9);
}

TEST(Body3dModelTest, JointsAreTheIssuesChains) {
  const BodyModel& m = Model3d();
  // root + per side 6 leg joints and 2 arm joints
  ASSERT_EQ(m.links.size(), 17u);
  EXPECT_EQ(m.PassiveLinks().size(), 10u);
  const Body3dParams p = WearerBody3dParams(1.60, 68.0);
  for (const char* side : {"_l", "_r"}) {
    const std::string s = side;
    // the chain pelvis -> hip flex -> ab/ad -> rotation (thigh) -> knee -> ankle -> subtalar
    const int foot = m.FindLink("foot" + s);
    const int talus = m.FindLink("talus" + s);
    const int shank = m.FindLink("shank" + s);
    const int thigh = m.FindLink("thigh" + s);
    const int abd = m.FindLink("hip_abd" + s);
    const int flex = m.FindLink("hip_flex" + s);
    ASSERT_GE(foot, 0);
    EXPECT_EQ(m.links[foot].parent, talus);
    EXPECT_EQ(m.links[talus].parent, shank);
    EXPECT_EQ(m.links[shank].parent, thigh);
    EXPECT_EQ(m.links[thigh].parent, abd);
    EXPECT_EQ(m.links[abd].parent, flex);
    EXPECT_EQ(m.links[flex].parent, 0);
    // actuated: hip flexion, knee, ankle; passive: the rest, with the stated law
    const int base = s == "_l" ? 0 : 3;
    EXPECT_EQ(m.links[flex].joint_index, base + 0);
    EXPECT_EQ(m.links[shank].joint_index, base + 1);
    EXPECT_EQ(m.links[talus].joint_index, base + 2);
    EXPECT_EQ(m.links[abd].joint_index, -1);
    EXPECT_DOUBLE_EQ(m.links[abd].passive.stiffness_Nm_per_rad,
                     p.hip_abduction.law.stiffness_Nm_per_rad);
    EXPECT_DOUBLE_EQ(m.links[abd].passive.damping_Nms_per_rad,
                     p.hip_abduction.law.damping_Nms_per_rad);
    EXPECT_NEAR(m.links[abd].upper_rad, p.hip_abduction.upper_rad, 1e-8);  // %.9g in the URDF
    EXPECT_DOUBLE_EQ(m.links[thigh].passive.stiffness_Nm_per_rad,
                     p.hip_rotation.law.stiffness_Nm_per_rad);
    EXPECT_DOUBLE_EQ(m.links[foot].passive.stiffness_Nm_per_rad,
                     p.subtalar.law.stiffness_Nm_per_rad);
    // hands end the arms, as "other" contacts
    const int fore = m.FindLink("forearm" + s);
    ASSERT_GE(fore, 0);
    EXPECT_EQ(m.links[m.links[fore].parent].name, "upper_arm" + s);
    EXPECT_EQ(m.links[fore].colliders.size(), 1u);
  }
}

TEST(Body3dModelTest, AbductionInversionAndInternalRotationAreAnatomical) {
  const BodyModel& m = Model3d();
  FloatingState s;
  s.passive_q_rad.assign(m.PassiveLinks().size(), 0.0);
  const std::vector<int> passive = m.PassiveLinks();
  auto set = [&](const std::string& name, double q) {
    for (size_t k = 0; k < passive.size(); ++k) {
      if (m.links[passive[k]].name == name) s.passive_q_rad[k] = q;
    }
  };
  const std::vector<Eigen::Isometry3d> zero = FloatingKinematics(m, s);
  set("hip_abd_l", 0.2);   // left thigh abducted: the left knee moves to +y (his left)
  set("hip_abd_r", 0.2);   // right: to -y
  set("thigh_l", 0.2);     // internal rotation: the left knee's front turns to -y (medial)
  set("foot_r", 0.2);      // right inversion: the sole faces medially (+y)
  const std::vector<Eigen::Isometry3d> moved = FloatingKinematics(m, s);
  const int shank_l = m.FindLink("shank_l");
  const int shank_r = m.FindLink("shank_r");
  EXPECT_GT(moved[shank_l].translation().y(), zero[shank_l].translation().y() + 0.05);
  EXPECT_LT(moved[shank_r].translation().y(), zero[shank_r].translation().y() - 0.05);
  const int thigh_l = m.FindLink("thigh_l");
  EXPECT_LT((moved[thigh_l].linear() * Eigen::Vector3d::UnitX()).y(), -0.1);
  // inversion alone (the right hip's abduction above tilts the sole the other way)
  set("hip_abd_r", 0.0);
  const std::vector<Eigen::Isometry3d> inverted = FloatingKinematics(m, s);
  const int foot_r = m.FindLink("foot_r");
  // the sole's outward normal is the foot's -z
  EXPECT_GT((inverted[foot_r].linear() * -Eigen::Vector3d::UnitZ()).y(), 0.1);
}

// ---- physics on the engines with a floating root ----

class Body3dStandTest : public ::testing::TestWithParam<std::string> {};

Environment NoChair() {
  Environment env;
  env.chair_present = false;
  return env;
}

// The sagittal joints held at 0 by stiff PD torques (the suit's units locked).
void HoldSagittal(PhysicsBackend* b) {
  const BodyState s = b->GetState();
  std::array<double, kNumJoints> tau{};
  // (explicit damping: h c / I < 2 for the lightest distal chain, a lifted foot, I ~ 0.015)
  for (int j = 0; j < kNumJoints; ++j) tau[j] = -3000.0 * s.q_rad[j] - 5.0 * s.qd_radps[j];
  b->SetJointTorques(tau);
}

struct StandResult {
  double weight_N = 0.0;          // sum of pad Fz, mean of the last 0.5 s
  double fz_left_N = 0.0;
  double fz_right_N = 0.0;
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();  // both feet
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  double pelvis_roll_rad = 0.0;
  FloatingState state;
  ContactReport contacts;
  std::array<Eigen::Vector3d, kNumPads> pads{};
  std::vector<std::string> other;
};

// Stands 3 s (the last 0.5 s averaged), or with a push (push_N to his left at the pelvis
// point push_at, eased in over 2 s by a half cosine) 6 s, averaged over the last 1.8 s: one
// period of the lightly damped sideways sway (the hips' and subtalar joints' springs against
// gravity, ~1.8 s), so what is left of it cancels.
StandResult Stand(const std::string& engine, double push_N, const Eigen::Vector3d& push_at_pelvis) {
  const int steps = push_N != 0.0 ? 6000 : 3000;
  const int average_from = push_N != 0.0 ? 4200 : 2500;
  BackendOptions opt;
  opt.root = RootJoint::kFloating;
  const Environment env = NoChair();
  auto b = MakeBackend(engine, Model3d(), env, opt);
  b->SetFloatingState(Body3dStandingState(Model3d(), env));
  StandResult r;
  int n = 0;
  for (int i = 0; i < steps; ++i) {
    HoldSagittal(b.get());
    if (push_N != 0.0) {
      const double ease = i < 2000 ? 0.5 - 0.5 * std::cos(kPi * i / 2000.0) : 1.0;
      b->AddExternalForce(0, b->LinkPose(0) * push_at_pelvis,
                          Eigen::Vector3d(0.0, ease * push_N, 0.0));
    }
    b->Step();
    const ContactReport c = b->Contacts();
    for (const std::string& o : c.other_contacts) r.other.push_back(o);
    if (i >= average_from) {
      const FloatingState s = b->GetFloatingState();
      const auto pads = PadContactPoints(Model3d(), s);
      for (int p = 0; p < kNumPads; ++p) {
        (p < 3 ? r.fz_left_N : r.fz_right_N) += c.pad_force_N[p].z();
      }
      r.cop += PadCop(c, pads);
      r.com += b->CenterOfMass();
      ++n;
    }
  }
  r.fz_left_N /= n;
  r.fz_right_N /= n;
  r.weight_N = r.fz_left_N + r.fz_right_N;
  r.cop /= n;
  r.com /= n;
  r.state = b->GetFloatingState();
  r.contacts = b->Contacts();
  r.pads = PadContactPoints(Model3d(), r.state);
  const Eigen::Matrix3d rot = r.state.root_orientation.toRotationMatrix();
  r.pelvis_roll_rad = std::atan2(rot(2, 1), rot(2, 2));
  return r;
}

TEST_P(Body3dStandTest, FeetCarryTheWeightAndTheCopIsUnderTheCom) {
  const StandResult r = Stand(GetParam(), 0.0, Eigen::Vector3d::Zero());
  const double w = Model3d().TotalMass() * kG;
  std::printf("figure %s stand: pads %.2f N of m g %.2f N (L %.2f, R %.2f); COP (%.4f, %.4f) m, "
              "CoM (%.4f, %.4f) m, feet at y = +-%.4f m, pelvis roll %.2e rad\n",
              GetParam().c_str(), r.weight_N, w, r.fz_left_N, r.fz_right_N, r.cop.x(), r.cop.y(),
              r.com.x(), r.com.y(), r.pads[0].y(), r.pelvis_roll_rad);
  EXPECT_NEAR(r.weight_N, w, 0.01 * w);
  EXPECT_TRUE(r.other.empty()) << "other contact: " << r.other.front();
  // symmetric body: the load splits evenly, the M-L COP is at the midline, between the feet
  EXPECT_NEAR(r.fz_left_N, r.fz_right_N, 0.02 * w);
  const double foot_y = r.pads[0].y();
  EXPECT_GT(foot_y, 0.05);
  EXPECT_LT(std::fabs(r.cop.y()), 0.005);
  // statics: the COP is under the CoM (A-P and M-L) within 5 mm
  EXPECT_NEAR(r.cop.x(), r.com.x(), 0.005);
  EXPECT_NEAR(r.cop.y(), r.com.y(), 0.005);
  EXPECT_LT(std::fabs(r.pelvis_roll_rad), 0.01);
}

TEST_P(Body3dStandTest, SidewaysPushMovesTheCopByStaticsAndLoadsTheHipAbductors) {
  const double push = 20.0;  // N, to his left, 0.3 m above the hip line (no foot lifts)
  const Eigen::Vector3d at(0.0, 0.0, 0.3);
  const StandResult r = Stand(GetParam(), push, at);
  const double w = Model3d().TotalMass() * kG;
  ASSERT_TRUE(r.other.empty()) << "other contact: " << r.other.front();
  EXPECT_NEAR(r.weight_N, w, 0.01 * w);
  // moments about the floor's x axis: W y_cop = W y_com + F z_push (pads at the floor)
  const double z_push = (Eigen::Isometry3d(Eigen::Translation3d(r.state.root_position_m) *
                                           r.state.root_orientation) *
                         at)
                            .z();
  const double cop_statics = (w * r.com.y() + push * z_push) / r.weight_N;
  std::printf("figure %s push %.0f N at z %.3f m: COP y %.4f m, statics %.4f m; CoM y %.4f m; "
              "Fz L %.1f N, R %.1f N; pelvis roll %.4f rad\n",
              GetParam().c_str(), push, z_push, r.cop.y(), cop_statics, r.com.y(), r.fz_left_N,
              r.fz_right_N, r.pelvis_roll_rad);
  EXPECT_NEAR(r.cop.y(), cop_statics, 0.02 * push * z_push / w + 0.001);
  EXPECT_GT(r.cop.y(), 0.02) << "the COP moves to the pushed side";
  EXPECT_GT(r.fz_left_N, r.fz_right_N + 0.5 * 2.0 * push * z_push / (2.0 * r.pads[0].y()))
      << "the left foot takes the load";
  EXPECT_GT(r.pelvis_roll_rad, -0.2);

  // the hip ab/ad law's moment balances the leg's external moment about its axis: pad
  // forces and the gravity of every link below the joint (static, the last step's state)
  const BodyModel& m = Model3d();
  const std::vector<Eigen::Isometry3d> poses = FloatingKinematics(m, r.state);
  const std::vector<int> passive = m.PassiveLinks();
  for (int side = 0; side < 2; ++side) {
    const std::string sfx = side == 0 ? "_l" : "_r";
    const int abd = m.FindLink("hip_abd" + sfx);
    size_t k = 0;
    while (passive[k] != abd) ++k;
    const double q = r.state.passive_q_rad[k];
    const double m_law = PassiveJointMoment(m.links[abd], q, 0.0);
    const Eigen::Vector3d centre = poses[abd].translation();
    const Eigen::Vector3d axis = poses[abd].linear() * m.links[abd].axis;
    double m_ext = 0.0;
    for (size_t i = 0; i < m.links.size(); ++i) {
      // the subtree below the joint: links whose ancestor chain reaches abd
      int a = static_cast<int>(i);
      while (a > abd) a = m.links[a].parent;
      if (a != abd || static_cast<int>(i) == abd) continue;
      const Eigen::Vector3d c = poses[i] * m.links[i].com_m;
      m_ext += ((c - centre).cross(Eigen::Vector3d(0.0, 0.0, -m.links[i].mass_kg * kG))).dot(axis);
    }
    for (int p = side * 3; p < side * 3 + 3; ++p) {
      m_ext += ((r.pads[p] - centre).cross(r.contacts.pad_force_N[p])).dot(axis);
    }
    SCOPED_TRACE("hip_abd" + sfx + ": q = " + std::to_string(q) + " rad, law " +
                 std::to_string(m_law) + " N m, external " + std::to_string(m_ext) + " N m");
    std::printf("figure %s hip_abd%s: q %.5f rad, law %.3f N m, leg's external moment %.3f N m\n",
                GetParam().c_str(), sfx.c_str(), q, m_law, m_ext);
    EXPECT_NEAR(m_law, -m_ext, 0.05 * std::fabs(m_ext) + 0.3);
    // pushed to his left with his feet planted: the left hip adducts, the right abducts, and
    // each law pushes back
    EXPECT_LT(side == 0 ? q : -q, 0.0);
    EXPECT_GT(std::fabs(m_law), 1.0);
  }
}

INSTANTIATE_TEST_SUITE_P(FloatingEngines, Body3dStandTest,
                         ::testing::Values("bullet", "ode", "mujoco"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

}  // namespace
}  // namespace halemu::emu

namespace halemu::emu {
namespace {

// Bad descriptions: each error names the source, the element and what is wrong.
std::string LoadError(const std::string& text) {
  try {
    LoadBody3dModel(text, "bad.urdf");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Body3dModelTest, BadDescriptionsAreRefusedNamingTheElement) {
  const std::string good = BuildBody3dUrdf(WearerBody3dParams(1.60, 68.0));
  // a passive joint without its law
  const size_t law = good.find("<halemu_passive stiffness");
  std::string no_law = good;
  no_law.erase(law, good.find("/>", law) + 2 - law);
  EXPECT_NE(LoadError(no_law).find("bad.urdf: joint 'hip_abd_l': a passive joint needs"),
            std::string::npos)
      << LoadError(no_law);
  // a negative stiffness
  const std::string negative = Replace(good, "stiffness=\"600\"", "stiffness=\"-600\"");
  EXPECT_NE(LoadError(negative).find("joint 'hip_abd_l'"), std::string::npos) << LoadError(negative);
  EXPECT_NE(LoadError(negative).find("stiffness must be finite and >= 0"), std::string::npos);
  // a pad on the shank instead of the foot
  const std::string moved = Replace(good, "<collision name=\"knee_l\">", "<collision name=\"pad_toe_l\">");
  EXPECT_NE(LoadError(moved).find("a pad must be on the child link of joint subtalar_l"),
            std::string::npos)
      << LoadError(moved);
  // an actuated joint missing
  const std::string renamed = Replace(good, "<joint name=\"knee_r\"", "<joint name=\"knee_x\"");
  EXPECT_NE(LoadError(renamed).find("joint 'knee_x': a passive joint needs"), std::string::npos)
      << LoadError(renamed);
  // a parameter out of range, named
  Body3dParams p = WearerBody3dParams(1.60, 68.0);
  p.subtalar.law.rest_rad = 1.0;  // outside its end stops
  try {
    BuildBody3dUrdf(p);
    ADD_FAILURE() << "accepted a rest angle outside the end stops";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Body3dParams.subtalar.law.rest_rad"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace halemu::emu

namespace halemu::emu {
namespace {

// One knee unit off (the issue's unilateral fault), the planar model cannot show it: stood
// with hips, knees and ankles flexed 15 / 30 / 15 deg and held, the left knee's torque drops
// to zero at 0.1 s. The left leg folds through the passive joints: the pelvis rolls down on
// the left, the weight goes onto the right foot and the M-L COP with it, while the CoM starts
// to fall toward the failed side. Signs from the mechanics; sizes against the other engine.
struct KneeOffResult {
  double fz_left_N, fz_right_N, pelvis_roll_rad, cop_y_m, com_y_m, knee_l_rad;
};

KneeOffResult KneeOff(const std::string& engine) {
  const BodyModel& m = Model3d();
  const Environment env = NoChair();
  BackendOptions opt;
  opt.root = RootJoint::kFloating;
  auto b = MakeBackend(engine, m, env, opt);
  const double deg = kPi / 180.0;
  const BodyState start = FeetFlatState(m, env, {15.0 * deg, 30.0 * deg, 15.0 * deg});
  b->SetState(start);  // the sagittal start of a floating body
  for (int i = 0; i < 600; ++i) {
    const BodyState s = b->GetState();
    std::array<double, kNumJoints> tau{};
    for (int j = 0; j < kNumJoints; ++j) {
      tau[j] = -3000.0 * (s.q_rad[j] - start.q_rad[j]) - 5.0 * s.qd_radps[j];
    }
    if (i >= 100) tau[1] = 0.0;  // knee_l: unit off
    b->SetJointTorques(tau);
    b->Step();
  }
  const ContactReport c = b->Contacts();
  const FloatingState f = b->GetFloatingState();
  const auto pads = PadContactPoints(m, f);
  KneeOffResult r{0.0, 0.0, 0.0, PadCop(c, pads).y(), b->CenterOfMass().y(), f.q_rad[1]};
  for (int p = 0; p < kNumPads; ++p) (p < 3 ? r.fz_left_N : r.fz_right_N) += c.pad_force_N[p].z();
  const Eigen::Matrix3d rot = f.root_orientation.toRotationMatrix();
  r.pelvis_roll_rad = std::atan2(rot(2, 1), rot(2, 2));
  EXPECT_TRUE(c.other_contacts.empty()) << engine << ": still on his feet at 0.6 s";
  return r;
}

TEST(Body3dKneeOffTest, OneKneeUnitOffRollsThePelvisAndLoadsTheOtherFoot) {
  const KneeOffResult ode = KneeOff("ode");
  const KneeOffResult mj = KneeOff("mujoco");
  for (const auto& [name, r] : {std::pair<const char*, KneeOffResult>{"ode", ode}, {"mujoco", mj}}) {
    std::printf("figure %s left knee off, 0.5 s after: Fz L %.0f N, R %.0f N; pelvis roll %.4f "
                "rad; M-L COP %.4f m; CoM y %.4f m; left knee %.3f rad (from 0.524)\n",
                name, r.fz_left_N, r.fz_right_N, r.pelvis_roll_rad, r.cop_y_m, r.com_y_m,
                r.knee_l_rad);
    SCOPED_TRACE(name);
    EXPECT_GT(r.knee_l_rad, 30.0 * kPi / 180.0 + 0.05) << "the left knee folds";
    EXPECT_GT(r.fz_right_N, 1.5 * r.fz_left_N) << "the weight goes onto the right foot";
    EXPECT_LT(r.pelvis_roll_rad, -0.02) << "the pelvis drops on the left";
    EXPECT_LT(r.cop_y_m, -0.015) << "the M-L COP moves to the right foot";
    EXPECT_GT(r.com_y_m, 0.01) << "the CoM falls toward the failed side";
  }
  // the two engines tell the same story
  EXPECT_NEAR(ode.pelvis_roll_rad, mj.pelvis_roll_rad, 0.05 * std::fabs(mj.pelvis_roll_rad));
  EXPECT_NEAR(ode.com_y_m, mj.com_y_m, 0.05 * std::fabs(mj.com_y_m));
  EXPECT_NEAR(ode.fz_right_N, mj.fz_right_N, 0.05 * mj.fz_right_N);
}

TEST(Body3dKneeOffTest, OnBulletTheSameKneeOffTellsTheSameStory) {
  // Bullet's floating root against the other two engines (each an independent solver of the
  // same description): the signs from the mechanics, the sizes within 5 % of MuJoCo's
  const KneeOffResult bt = KneeOff("bullet");
  const KneeOffResult mj = KneeOff("mujoco");
  std::printf("figure bullet left knee off, 0.5 s after: Fz L %.0f N, R %.0f N; pelvis roll %.4f "
              "rad; M-L COP %.4f m; CoM y %.4f m; left knee %.3f rad (from 0.524)\n",
              bt.fz_left_N, bt.fz_right_N, bt.pelvis_roll_rad, bt.cop_y_m, bt.com_y_m,
              bt.knee_l_rad);
  EXPECT_GT(bt.knee_l_rad, 30.0 * kPi / 180.0 + 0.05) << "the left knee folds";
  EXPECT_GT(bt.fz_right_N, 1.5 * bt.fz_left_N) << "the weight goes onto the right foot";
  EXPECT_LT(bt.pelvis_roll_rad, -0.02) << "the pelvis drops on the left";
  EXPECT_LT(bt.cop_y_m, -0.015) << "the M-L COP moves to the right foot";
  EXPECT_GT(bt.com_y_m, 0.01) << "the CoM falls toward the failed side";
  EXPECT_NEAR(bt.pelvis_roll_rad, mj.pelvis_roll_rad, 0.05 * std::fabs(mj.pelvis_roll_rad));
  EXPECT_NEAR(bt.com_y_m, mj.com_y_m, 0.05 * std::fabs(mj.com_y_m));
  EXPECT_NEAR(bt.fz_right_N, mj.fz_right_N, 0.05 * mj.fz_right_N);
}

}  // namespace
}  // namespace halemu::emu

namespace halemu::emu {
namespace {

// Random 3-D states of the 3-D body, passive joints included, written and read back: every
// link frame equals the model's kinematics, every angle and rate comes back (the engines'
// hinge conventions match the model's axes, passive joints too).
TEST_P(Body3dStandTest, RandomStatesReadBackAsTheModelsKinematics) {
  const BodyModel& m = Model3d();
  BackendOptions opt;
  opt.root = RootJoint::kFloating;
  auto b = MakeBackend(GetParam(), m, NoChair(), opt);
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 5; ++trial) {
    FloatingState s;
    s.root_position_m = Eigen::Vector3d(u(rng), u(rng), 1.5 + u(rng));
    s.root_orientation = Eigen::Quaterniond(
        Eigen::AngleAxisd(2.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1.0).normalized()));
    for (int j = 0; j < kNumJoints; ++j) {
      s.q_rad[j] = u(rng);
      s.qd_radps[j] = u(rng);
    }
    for (size_t k = 0; k < m.PassiveLinks().size(); ++k) {
      s.passive_q_rad.push_back(0.5 * u(rng));
      s.passive_qd_radps.push_back(u(rng));
    }
    b->SetFloatingState(s);
    const std::vector<Eigen::Isometry3d> poses = FloatingKinematics(m, s);
    for (size_t i = 0; i < m.links.size(); ++i) {
      const Eigen::Isometry3d got = b->LinkPose(static_cast<int>(i));
      EXPECT_LT((got.translation() - poses[i].translation()).norm(), 1e-9) << m.links[i].name;
      EXPECT_LT((got.linear() - poses[i].linear()).norm(), 1e-9) << m.links[i].name;
    }
    const FloatingState back = b->GetFloatingState();
    ASSERT_EQ(back.passive_q_rad.size(), s.passive_q_rad.size());
    for (size_t k = 0; k < s.passive_q_rad.size(); ++k) {
      EXPECT_NEAR(back.passive_q_rad[k], s.passive_q_rad[k], 1e-9) << k;
      EXPECT_NEAR(back.passive_qd_radps[k], s.passive_qd_radps[k], 1e-9) << k;
    }
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_NEAR(back.q_rad[j], s.q_rad[j], 1e-9);
      EXPECT_NEAR(back.qd_radps[j], s.qd_radps[j], 1e-9);
    }
  }
}

}  // namespace
}  // namespace halemu::emu
