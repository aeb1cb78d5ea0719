// SPDX-License-Identifier: MIT
// Engine conformance: the same engine-truth checks for every PhysicsBackend engine
// (value-parameterised over {"bullet", "ode", "mujoco"}), each against an independent reference:
// the model's kinematics, static equilibrium (weight on the pads), analytic gravity torques
// by hand, the linearised compound pendulum of the hanging leg, energy with no damping,
// momentum in zero gravity, a body on an incline sticking or sliding per its friction, forces
// acting at their points, the COP following a lean, dt vs dt/2 convergence, joint drift,
// bit-identical determinism, and the same seed giving the same plant trace.
// Then one cross-engine comparison whose tolerance is built from each engine's own dt vs
// dt/2 error (docs/model.md, "ODE backend" and "Comparing engines").
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"
#include "halemu/emu/plant.hpp"
#include "halemu/emu/recorder.hpp"
#include "halemu/emu/scenario.hpp"

namespace halemu::emu {
namespace {

const BodyModel& Model() {
  static const BodyModel model = LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()), "default");
  return model;
}

Environment NoChair() {
  Environment env;
  env.chair_present = false;
  return env;
}

// Joint-space PD towards a posture (the test's own stand-in for the power units). Explicit
// damping needs kd h / I < 2 for the smallest inertia about a joint (the foot's ~0.017 kg m^2
// about the ankle), hence the small ankle kd.
std::array<double, kNumJoints> Pd(const BodyState& s, const BodyState& target) {
  const double kp[3] = {4000.0, 4000.0, 2000.0};
  const double kd[3] = {200.0, 80.0, 15.0};
  std::array<double, kNumJoints> tau{};
  for (int j = 0; j < kNumJoints; ++j) {
    tau[j] = -kp[j % 3] * (s.q_rad[j] - target.q_rad[j]) - kd[j % 3] * s.qd_radps[j];
  }
  return tau;
}

// A viscous hand on the pelvis (like a therapist steadying the wearer): damps the sway the
// joint PD leaves underdamped; vanishes at rest.
void SteadyPelvis(PhysicsBackend& b, double c_Ns_per_m = 2000.0) {
  b.AddExternalForce(0, b.LinkPose(0).translation(), -c_Ns_per_m * b.LinkLinearVelocity(0));
}

double PadSumZ(const ContactReport& c) {
  double f = 0.0;
  for (const Eigen::Vector3d& p : c.pad_force_N) f += p.z();
  return f;
}

// True if link i is in the subtree rooted at link j (j on i's parent chain, or i == j).
bool InSubtree(const BodyModel& model, int i, int j) {
  while (i >= 0 && i != j) i = model.links[i].parent;
  return i == j;
}

// Gravity torque each joint must supply to hold a posture still, by hand: for joint j, the
// y-moment of gravity on its distal subtree about the joint, g * sum m_i (x_i - x_j), projected
// on the joint's world axis (flexion positive).
std::array<double, kNumJoints> HoldingTorques(const BodyModel& model, const BodyState& s,
                                              double g) {
  const std::vector<Eigen::Isometry3d> poses = ForwardKinematics(model, s);
  std::array<double, kNumJoints> tau{};
  for (int j = 1; j < static_cast<int>(model.links.size()); ++j) {
    double moment_y = 0.0;
    for (int i = j; i < static_cast<int>(model.links.size()); ++i) {
      if (!InSubtree(model, i, j)) continue;
      const Eigen::Vector3d r = poses[i] * model.links[i].com_m - poses[j].translation();
      moment_y += r.x() * model.links[i].mass_kg * g;  // (r x (0, 0, -m g))_y = r_x m g
    }
    const double axis_y = (poses[j].linear() * model.links[j].axis).y();
    tau[model.links[j].joint_index] = -axis_y * moment_y;
  }
  return tau;
}

// Kinetic + potential energy of the whole body through the interface's link velocities.
double Energy(const PhysicsBackend& b, const BodyModel& model, double g) {
  double e = 0.0;
  for (size_t i = 0; i < model.links.size(); ++i) {
    const int link = static_cast<int>(i);
    const Eigen::Isometry3d pose = b.LinkPose(link);
    const Eigen::Vector3d w = b.LinkAngularVelocity(link);
    const Eigen::Vector3d v_com =
        b.LinkLinearVelocity(link) + w.cross(pose.linear() * model.links[i].com_m);
    const Eigen::Matrix3d inertia_W =
        pose.linear() * model.links[i].inertia_kgm2 * pose.linear().transpose();
    e += 0.5 * model.links[i].mass_kg * v_com.squaredNorm() + 0.5 * w.dot(inertia_W * w) +
         model.links[i].mass_kg * g * (pose * model.links[i].com_m).z();
  }
  return e;
}

// Linear momentum of the model links through the interface.
Eigen::Vector3d Momentum(const PhysicsBackend& b, const BodyModel& model) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < model.links.size(); ++i) {
    const int link = static_cast<int>(i);
    const Eigen::Vector3d v_com =
        b.LinkLinearVelocity(link) +
        b.LinkAngularVelocity(link).cross(b.LinkPose(link).linear() * model.links[i].com_m);
    p += model.links[i].mass_kg * v_com;
  }
  return p;
}

// Joint constraint error, worst over the six joints: the distance between a joint's position
// seen from the parent link (parent pose * joint origin) and from the child link (its frame
// origin), and the angle between the joint axis seen from both. Zero in reduced coordinates;
// the constraint drift in maximal coordinates.
struct JointError {
  double separation_m = 0.0;
  double tilt_rad = 0.0;
};

JointError JointErrors(const PhysicsBackend& b, const BodyModel& model) {
  JointError e;
  for (size_t i = 1; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    const Eigen::Isometry3d from_parent = b.LinkPose(l.parent) * l.joint_origin;
    const Eigen::Isometry3d from_child = b.LinkPose(static_cast<int>(i));
    e.separation_m =
        std::max(e.separation_m, (from_parent.translation() - from_child.translation()).norm());
    const Eigen::Vector3d axis_p = from_parent.linear() * l.axis;
    const Eigen::Vector3d axis_c = from_child.linear() * l.axis;
    e.tilt_rad = std::max(e.tilt_rad, std::atan2(axis_p.cross(axis_c).norm(), axis_p.dot(axis_c)));
  }
  return e;
}

class Engine : public ::testing::TestWithParam<const char*> {
 protected:
  std::unique_ptr<PhysicsBackend> Make(const Environment& env,
                                       const BackendOptions& opt = BackendOptions{}) const {
    return MakeBackend(GetParam(), Model(), env, opt);
  }
  std::string Name() const { return GetParam(); }
};

TEST_P(Engine, ReportsItsNameAndRejectsABadStep) {
  EXPECT_EQ(Make(NoChair())->Name(), Name());
  BackendOptions bad;
  bad.h_s = 0.0;
  EXPECT_THROW(Make(NoChair(), bad), std::runtime_error);
  bad.h_s = 0.02;
  EXPECT_THROW(Make(NoChair(), bad), std::runtime_error);
}

TEST_P(Engine, LinkPosesAndStateMatchTheModelKinematics) {
  // GIVEN random states WHEN teleported THEN the state reads back and the engine's link
  // frames and velocities are the model's kinematics (checks every sign convention)
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (bool fixed : {false, true}) {
    BackendOptions opt;
    opt.fixed_root = fixed;
    auto b = Make(NoChair(), opt);
    for (int trial = 0; trial < 5; ++trial) {
      BodyState s;
      s.root_x_m = 0.3 * u(rng);
      s.root_z_m = 1.0 + 0.2 * u(rng);
      s.root_pitch_rad = 0.5 * u(rng);
      for (int j = 0; j < kNumJoints; ++j) {
        s.q_rad[j] = 0.8 * u(rng);
        s.qd_radps[j] = u(rng);
      }
      s.root_vx_mps = fixed ? 0.0 : u(rng);
      s.root_vz_mps = fixed ? 0.0 : u(rng);
      s.root_pitch_rate_radps = fixed ? 0.0 : u(rng);
      b->SetState(s);
      const BodyState got = b->GetState();
      EXPECT_NEAR(got.root_x_m, s.root_x_m, 1e-9);
      EXPECT_NEAR(got.root_z_m, s.root_z_m, 1e-9);
      EXPECT_NEAR(got.root_pitch_rad, s.root_pitch_rad, 1e-9);
      EXPECT_NEAR(got.root_vx_mps, s.root_vx_mps, 1e-9);
      EXPECT_NEAR(got.root_vz_mps, s.root_vz_mps, 1e-9);
      EXPECT_NEAR(got.root_pitch_rate_radps, s.root_pitch_rate_radps, 1e-9);
      for (int j = 0; j < kNumJoints; ++j) {
        EXPECT_NEAR(got.q_rad[j], s.q_rad[j], 1e-9) << "joint " << j;
        EXPECT_NEAR(got.qd_radps[j], s.qd_radps[j], 1e-9) << "joint " << j;
      }
      const std::vector<Eigen::Isometry3d> fk = ForwardKinematics(Model(), s);
      for (int i = 0; i < static_cast<int>(fk.size()); ++i) {
        EXPECT_TRUE(b->LinkPose(i).isApprox(fk[i], 1e-9)) << "link " << Model().links[i].name;
      }
      EXPECT_TRUE(b->CenterOfMass().isApprox(KinematicCenterOfMass(Model(), s), 1e-9));
      // velocities: finite difference of the model's FK along the state's velocity
      const double eps = 1e-7;
      BodyState ahead = s;
      ahead.root_x_m += eps * s.root_vx_mps;
      ahead.root_z_m += eps * s.root_vz_mps;
      ahead.root_pitch_rad += eps * s.root_pitch_rate_radps;
      for (int j = 0; j < kNumJoints; ++j) ahead.q_rad[j] += eps * s.qd_radps[j];
      const std::vector<Eigen::Isometry3d> fk2 = ForwardKinematics(Model(), ahead);
      for (int i = 0; i < static_cast<int>(fk.size()); ++i) {
        const Eigen::Vector3d v = (fk2[i].translation() - fk[i].translation()) / eps;
        EXPECT_LT((b->LinkLinearVelocity(i) - v).norm(), 1e-5) << Model().links[i].name;
        const Eigen::AngleAxisd d(fk2[i].linear() * fk[i].linear().transpose());
        const Eigen::Vector3d w = d.axis() * d.angle() / eps;
        EXPECT_LT((b->LinkAngularVelocity(i) - w).norm(), 1e-5) << Model().links[i].name;
      }
    }
  }
}

TEST_P(Engine, FlexionTorqueFlexesTheJoint) {
  // GIVEN a pinned upright root, no gravity, no contacts WHEN +1 N m acts on one joint
  // THEN that joint's angle grows and its distal link rotates about +y of the joint axis
  Environment env = NoChair();
  env.gravity_mps2 = 0.0;
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = Make(env, opt);
  for (int j = 0; j < kNumJoints; ++j) {
    BodyState s;
    s.root_z_m = 1.2;
    b->SetState(s);
    for (int k = 0; k < 20; ++k) {
      std::array<double, kNumJoints> tau{};
      tau[j] = 1.0;
      b->SetJointTorques(tau);
      b->Step();
    }
    const BodyState got = b->GetState();
    EXPECT_GT(got.q_rad[j], 0.0) << "joint " << j;
    EXPECT_GT(got.qd_radps[j], 0.0) << "joint " << j;
  }
}

TEST_P(Engine, QuietStandingPutsTheWeightOnThePads) {
  // GIVEN the body standing on its pads, joints PD-held, no chair
  const Environment env = NoChair();
  auto b = Make(env);
  const BodyState target = StandingState(Model(), env);
  b->SetState(target);
  // WHEN it settles (1.5 s) and we average the last 0.5 s
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  double left = 0.0;
  double cop_moment = 0.0;
  double com_x = 0.0;
  double squeeze = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    SteadyPelvis(*b);
    b->Step();
    if (k < 1500) continue;
    const ContactReport c = b->Contacts();
    for (int pad = 0; pad < kNumPads; ++pad) {
      total += c.pad_force_N[pad];
      squeeze = std::max(squeeze, std::fabs(c.pad_force_N[pad].x()));
      if (pad < 3) left += c.pad_force_N[pad].z();
      const int foot = Model().FindLink(pad < 3 ? "foot_l" : "foot_r");
      for (const Collider& col : Model().links[foot].colliders) {
        if (col.pad_index == pad) {
          cop_moment += c.pad_force_N[pad].z() * (b->LinkPose(foot) * col.position_m).x();
        }
      }
      EXPECT_GE(c.pad_force_N[pad].z(), 0.0);
    }
    com_x += b->CenterOfMass().x();
    EXPECT_TRUE(c.other_contacts.empty());
    EXPECT_EQ(c.seat_force_N.norm(), 0.0);
    ++n;
  }
  total /= n;
  left /= n;
  const double mg = Model().TotalMass() * env.gravity_mps2;
  // THEN the pads carry m g within 1 %, half per side, no net horizontal force, and the
  // centre of pressure lies under the centre of mass (static moment balance)
  EXPECT_NEAR(total.z(), mg, 0.01 * mg);
  EXPECT_NEAR(left / total.z(), 0.5, 0.01);
  EXPECT_LT(std::hypot(total.x(), total.y()), 0.01 * mg);
  EXPECT_NEAR(cop_moment / n / total.z(), com_x / n, 0.002);
  // (the split of friction among the pads is statically indeterminate: printed, not checked)
  std::printf(
      "[%s] quiet standing: pads %.2f N vs m g %.2f N (%+.3f %%), left share %.4f, "
      "largest pad |f_x| %.2f N\n",
      Name().c_str(), total.z(), mg, 100.0 * (total.z() - mg) / mg, left / total.z(), squeeze);
}

TEST_P(Engine, FrictionHoldsAHorizontalPush) {
  // GIVEN quiet standing WHEN a 40 N forward push acts on the pelvis THEN the floor's friction
  // on the pads balances it and the body does not slide away
  const Environment env = NoChair();
  auto b = Make(env);
  const BodyState target = StandingState(Model(), env);
  b->SetState(target);
  Eigen::Vector3d pads = Eigen::Vector3d::Zero();
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    const Eigen::Vector3d damper = -2000.0 * b->LinkLinearVelocity(0);
    SteadyPelvis(*b);
    b->AddExternalForce(0, b->LinkPose(0) * Eigen::Vector3d(0.0, 0.0, 0.1),
                        Eigen::Vector3d(40.0, 0.0, 0.0));
    b->Step();
    if (k >= 1500) {
      for (const Eigen::Vector3d& f : b->Contacts().pad_force_N) pads += f;
      applied += damper + Eigen::Vector3d(40.0, 0.0, 0.0);
      ++n;
    }
  }
  pads /= n;
  applied /= n;
  EXPECT_NEAR(applied.x(), 40.0, 2.0);
  EXPECT_NEAR(pads.x(), -applied.x(), 0.01 * applied.x());
  EXPECT_NEAR(pads.z(), Model().TotalMass() * env.gravity_mps2, 0.01 * pads.z());
  EXPECT_NEAR(b->GetState().root_x_m, target.root_x_m, 0.05);
}

TEST_P(Engine, SeatedWeightSplitsBetweenSeatAndPads) {
  // GIVEN the seated posture on the chair, joints held WHEN settled THEN seat + pads = m g
  const Environment env;
  auto b = Make(env);
  const BodyState target = SeatedState(Model(), env);
  b->SetState(target);
  double seat = 0.0;
  double pads = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    SteadyPelvis(*b);
    b->Step();
    if (k >= 1500) {
      seat += b->Contacts().seat_force_N.z();
      pads += PadSumZ(b->Contacts());
      EXPECT_TRUE(b->Contacts().other_contacts.empty());
      ++n;
    }
  }
  const double mg = Model().TotalMass() * env.gravity_mps2;
  EXPECT_NEAR((seat + pads) / n, mg, 0.01 * mg);
  EXPECT_GT(seat / n, 0.6 * mg);   // the thighs and HAT rest on the seat
  EXPECT_GT(pads / n, 0.05 * mg);  // shanks and feet on the floor
  std::printf("[%s] seated: seat %.1f N + pads %.1f N vs m g %.1f N\n", Name().c_str(), seat / n,
              pads / n, mg);
}

TEST_P(Engine, OtherBodyPartsOnTheFloorAreReported) {
  // GIVEN the body lying on its back (root pitched -90 deg) just penetrating the floor
  auto b = Make(NoChair());
  BodyState s;
  s.root_pitch_rad = -kPi / 2;
  s.root_z_m = 0.12;  // the trunk sphere (r 0.128) touches
  b->SetState(s);
  b->Step();
  const std::vector<std::string>& other = b->Contacts().other_contacts;
  EXPECT_NE(std::find(other.begin(), other.end(), "pelvis"), other.end());
  // and a teleport forgets them
  b->SetState(StandingState(Model(), NoChair()));
  EXPECT_TRUE(b->Contacts().other_contacts.empty());
}

TEST_P(Engine, BodyPartsDoNotCollideWithEachOther) {
  // GIVEN a body variant with a 0.3 m sphere on the left shank that overlaps the thigh, the
  // foot and the other leg, high above the floor, no gravity, at rest WHEN stepped THEN
  // nothing pushes the links apart and no contact is reported (self-collision filtered)
  BodyModel model = Model();
  Collider big;
  big.shape = Collider::Shape::kSphere;
  big.radius_m = 0.3;
  big.role = ContactRole::kOther;
  model.links[model.FindLink("shank_l")].colliders.push_back(big);
  Environment env;
  env.gravity_mps2 = 0.0;
  auto b = MakeBackend(Name(), model, env, BackendOptions{});
  BodyState s;
  s.root_z_m = 3.0;
  s.q_rad = {0.3, 0.5, 0.1, -0.2, 0.3, 0.0};
  b->SetState(s);
  for (int k = 0; k < 200; ++k) {
    b->Step();
    EXPECT_TRUE(b->Contacts().other_contacts.empty());
  }
  const BodyState got = b->GetState();
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(got.q_rad[j], s.q_rad[j], 1e-9) << j;
  EXPECT_NEAR(got.root_z_m, s.root_z_m, 1e-9);
}

TEST_P(Engine, AnalyticGravityTorquesHoldRandomPosturesStill) {
  // GIVEN a pinned root, no contacts, random postures WHEN the hand-computed gravity torques
  // are applied THEN nothing moves; 2 % less torque visibly does (the check has teeth)
  const double g = 9.81;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = Make(NoChair(), opt);
  for (int trial = 0; trial < 6; ++trial) {
    BodyState s;
    s.root_z_m = 1.2;
    s.root_pitch_rad = 0.4 * u(rng);
    for (int j = 0; j < kNumJoints; ++j) s.q_rad[j] = 1.0 * u(rng);
    const std::array<double, kNumJoints> tau = HoldingTorques(Model(), s, g);
    for (double scale : {1.0, 0.98}) {
      b->SetState(s);
      for (int k = 0; k < 300; ++k) {
        std::array<double, kNumJoints> t = tau;
        for (double& x : t) x *= scale;
        b->SetJointTorques(t);
        b->Step();
      }
      double drift = 0.0;
      for (int j = 0; j < kNumJoints; ++j) {
        drift = std::max(drift, std::fabs(b->GetState().q_rad[j] - s.q_rad[j]));
      }
      if (scale == 1.0) {
        EXPECT_LT(drift, 1e-6) << "trial " << trial;
      } else {
        EXPECT_GT(drift, 1e-3) << "trial " << trial;
      }
    }
  }
}

// The hanging left leg (root pinned upright, contacts off) as a linearised 3-DOF compound
// pendulum: equilibrium, mass matrix and gravity stiffness by hand (finite differences of the
// model's kinematics), slowest mode from K v = w^2 M v (for one link this is the compound
// pendulum T = 2 pi sqrt(I_pivot / (m g d))).
struct LegModes {
  Eigen::Vector3d q_eq;
  double omega1;
  Eigen::Vector3d v1;
};

LegModes HangingLegModes(const BodyModel& model, const BodyState& base, double g) {
  const int links[3] = {model.FindLink("thigh_l"), model.FindLink("shank_l"),
                        model.FindLink("foot_l")};
  auto state_of = [&](const Eigen::Vector3d& q) {
    BodyState s = base;
    for (int j = 0; j < 3; ++j) s.q_rad[j] = q[j];
    return s;
  };
  auto potential = [&](const Eigen::Vector3d& q) {
    const auto poses = ForwardKinematics(model, state_of(q));
    double v = 0.0;
    for (int i : links) v += model.links[i].mass_kg * g * (poses[i] * model.links[i].com_m).z();
    return v;
  };
  const double e = 1e-5;
  auto gradient = [&](const Eigen::Vector3d& q) {
    Eigen::Vector3d gr;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = e;
      gr[a] = (potential(q + d) - potential(q - d)) / (2 * e);
    }
    return gr;
  };
  auto hessian = [&](const Eigen::Vector3d& q) {
    Eigen::Matrix3d h;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = e;
      h.col(a) = (gradient(q + d) - gradient(q - d)) / (2 * e);
    }
    return Eigen::Matrix3d(0.5 * (h + h.transpose()));
  };
  // equilibrium: Newton on the gradient of the potential
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (int it = 0; it < 30; ++it) q -= hessian(q).ldlt().solve(gradient(q));
  // mass matrix: sum m J_v^T J_v + I_yy J_w^T J_w (planar), Jacobians by differences
  Eigen::Matrix3d mass = Eigen::Matrix3d::Zero();
  for (int i : links) {
    Eigen::Matrix3d jv;
    Eigen::RowVector3d jw;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = e;
      const auto p1 = ForwardKinematics(model, state_of(q + d));
      const auto p0 = ForwardKinematics(model, state_of(q - d));
      jv.col(a) = (p1[i] * model.links[i].com_m - p0[i] * model.links[i].com_m) / (2 * e);
      const Eigen::Matrix3d r1 = p1[i].linear();
      const Eigen::Matrix3d r0 = p0[i].linear();
      jw[a] = (std::atan2(r1(0, 2), r1(0, 0)) - std::atan2(r0(0, 2), r0(0, 0))) / (2 * e);
    }
    mass += model.links[i].mass_kg * jv.transpose() * jv +
            model.links[i].inertia_kgm2(1, 1) * jw.transpose() * jw;
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> modes(hessian(q), mass);
  LegModes out;
  out.q_eq = q;
  out.omega1 = std::sqrt(modes.eigenvalues()[0]);
  out.v1 = modes.eigenvectors().col(0);
  out.v1 /= out.v1.cwiseAbs().maxCoeff();
  return out;
}

TEST_P(Engine, HangingLegSwingsWithTheCompoundPendulumPeriod) {
  const double g = 9.81;
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = Make(NoChair(), opt);
  BodyState base;
  base.root_z_m = 1.5;
  const LegModes modes = HangingLegModes(Model(), base, g);
  // GIVEN the slowest mode excited at 0.02 rad WHEN released THEN the hip angle's period (from
  // interpolated upward zero crossings over 5 cycles) is 2 pi / w1 within 0.2 %
  BodyState s = base;
  for (int j = 0; j < 3; ++j) s.q_rad[j] = modes.q_eq[j] + 0.02 * modes.v1[j];
  b->SetState(s);
  std::vector<double> crossings;
  double prev = s.q_rad[0] - modes.q_eq[0];
  const double h = b->TimeStep();
  for (int k = 1; k <= 12000 && crossings.size() < 6; ++k) {
    b->Step();
    const double x = b->GetState().q_rad[0] - modes.q_eq[0];
    if (prev < 0.0 && x >= 0.0) crossings.push_back(h * (k - 1 + prev / (prev - x)));
    prev = x;
  }
  ASSERT_EQ(crossings.size(), 6u);
  const double period = (crossings.back() - crossings.front()) / 5.0;
  const double expected = 2.0 * kPi / modes.omega1;
  EXPECT_NEAR(period, expected, 0.002 * expected);
  std::printf("[%s] hanging leg: period %.5f s vs linearised %.5f s (%+.3f %%)\n", Name().c_str(),
              period, expected, 100.0 * (period - expected) / expected);
}

// Largest |E(t) - E(0)| of the undamped left-leg swing (0.6 rad from hanging, root pinned,
// contacts off) over 5 s at step h.
double SwingEnergyError(const std::string& engine, double h) {
  const double g = 9.81;
  BackendOptions opt;
  opt.h_s = h;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = MakeBackend(engine, Model(), NoChair(), opt);
  BodyState s;
  s.root_z_m = 1.5;
  s.q_rad[0] = 0.6;
  b->SetState(s);
  const double e0 = Energy(*b, Model(), g);
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(5.0 / h));
  for (int k = 0; k < steps; ++k) {
    b->Step();
    worst = std::max(worst, std::fabs(Energy(*b, Model(), g) - e0));
  }
  return worst;
}

TEST_P(Engine, UndampedSwingEnergyDriftIsBoundedAndShrinksWithTheStep) {
  // GIVEN no damping anywhere WHEN the leg swings 5 s THEN the energy error stays below 2 % of
  // the swing energy at h = 1 ms and shrinks when h halves (integration error, not a leak)
  const double e1 = SwingEnergyError(Name(), 0.001);
  const double e2 = SwingEnergyError(Name(), 0.0005);
  const double leg_mass =
      Model().links[1].mass_kg + Model().links[2].mass_kg + Model().links[3].mass_kg;
  const double swing = leg_mass * 9.81 * 0.3 * (1.0 - std::cos(0.6));  // ~ m g d (1 - cos)
  EXPECT_LT(e1, 0.02 * swing);
  EXPECT_NEAR(e2 / e1, 0.5, 0.1);  // first order in h
  std::printf(
      "[%s] undamped swing 5 s: max |E - E0| = %.4g J at 1 ms (%.2f %% of %.2f J), "
      "%.4g J at 0.5 ms (ratio %.2f)\n",
      Name().c_str(), e1, 100.0 * e1 / swing, swing, e2, e2 / e1);
}

TEST_P(Engine, ZeroGravityFreeBodyKeepsItsMomentum) {
  // GIVEN no gravity, contacts off, a floating body drifting at 0.3 m/s WHEN only internal
  // joint torques act for 1 s THEN its linear momentum stays M v0 (within 0.1 %)
  Environment env = NoChair();
  env.gravity_mps2 = 0.0;
  BackendOptions opt;
  opt.contacts = false;
  auto b = Make(env, opt);
  BodyState s;
  s.root_z_m = 1.0;
  s.root_vx_mps = 0.3;
  s.root_vz_mps = -0.1;
  b->SetState(s);
  const Eigen::Vector3d p0 = Momentum(*b, Model());
  EXPECT_NEAR(p0.x(), Model().TotalMass() * 0.3, 1e-9);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    // a kicking motion of a few tenths of a radian per joint
    const double w = std::sin(2.0 * kPi * 1.5 * k * b->TimeStep());
    b->SetJointTorques({8.0 * w, -4.0 * w, 0.3 * w, -6.0 * w, 3.0 * w, -0.2 * w});
    b->Step();
    worst = std::max(worst, (Momentum(*b, Model()) - p0).norm());
  }
  EXPECT_LT(worst, 0.001 * p0.norm());
  double q_range = 0.0;
  for (double q : b->GetState().q_rad) q_range = std::max(q_range, std::fabs(q));
  EXPECT_GT(q_range, 0.1);  // the joints really moved
  std::printf("[%s] zero gravity: max |p - p0| = %.3g N s of %.3g N s (max |q| %.2f rad)\n",
              Name().c_str(), worst, p0.norm(), q_range);
}

TEST_P(Engine, JointsStayTogetherOverTenSeconds) {
  // GIVEN 10 s of PD-held standing with a 40 N m, 0.5 Hz push on the left knee only
  // (asymmetric) WHEN each joint is seen from both of its links THEN they stay within 0.1 mm
  // and 1e-4 rad (exact in reduced coordinates; ODE's maximal coordinates drift and its ERP
  // pulls them back every step)
  const Environment env = NoChair();
  auto b = Make(env);
  const BodyState target = StandingState(Model(), env);
  b->SetState(target);
  JointError worst;
  JointError last_second;
  for (int k = 0; k < 10000; ++k) {
    std::array<double, kNumJoints> tau = Pd(b->GetState(), target);
    tau[1] += 40.0 * std::sin(2.0 * kPi * 0.5 * k * b->TimeStep());
    b->SetJointTorques(tau);
    SteadyPelvis(*b);
    b->Step();
    const JointError e = JointErrors(*b, Model());
    worst.separation_m = std::max(worst.separation_m, e.separation_m);
    worst.tilt_rad = std::max(worst.tilt_rad, e.tilt_rad);
    if (k >= 9000) {
      last_second.separation_m = std::max(last_second.separation_m, e.separation_m);
      last_second.tilt_rad = std::max(last_second.tilt_rad, e.tilt_rad);
    }
  }
  EXPECT_LT(worst.separation_m, 1e-4);
  EXPECT_LT(worst.tilt_rad, 1e-4);
  std::printf(
      "[%s] 10 s standing with knee push: max joint separation %.3g m, axis tilt %.3g "
      "rad (last second: %.3g m, %.3g rad)\n",
      Name().c_str(), worst.separation_m, worst.tilt_rad, last_second.separation_m,
      last_second.tilt_rad);
}

// The two standard contact motions of the cross-engine comparison, joints PD-held towards the
// target posture, pelvis steadied, sampled every 1 ms:
//  kSeatDrop: dropped 2 cm onto the chair, feet on the floor (impact, then seated rest);
//  kStandUp:  from a slight crouch (hip 0.1, knee 0.2, ankle 0.1 rad, feet flat) pulled up
//             to quiet standing by the PD (pads loading and unloading, then standing rest).
enum class Motion { kSeatDrop, kStandUp };

struct Trace {
  std::vector<BodyState> states;
  std::vector<ContactReport> contacts;
};

Trace RunMotion(const std::string& engine, Motion motion, double h, double duration_s,
                double chair_stiffness_scale = 1.0) {
  Environment env;
  env.chair_present = motion == Motion::kSeatDrop;
  env.body_chair.stiffness_N_per_m *= chair_stiffness_scale;
  BackendOptions opt;
  opt.h_s = h;
  auto b = MakeBackend(engine, Model(), env, opt);
  BodyState target;
  BodyState start;
  if (motion == Motion::kSeatDrop) {
    target = SeatedState(Model(), env);
    start = target;
    start.root_z_m += 0.02;
  } else {
    target = StandingState(Model(), env);
    start = FeetFlatState(Model(), env, {0.1, 0.2, 0.1});
  }
  b->SetState(start);
  Trace trace;
  const int per_ms = static_cast<int>(std::lround(0.001 / h));
  const int n_ms = static_cast<int>(std::lround(duration_s * 1e3));
  for (int ms = 0; ms < n_ms; ++ms) {
    ContactReport mean;
    mean.pad_force_N.fill(Eigen::Vector3d::Zero());
    mean.seat_force_N.setZero();
    for (int k = 0; k < per_ms; ++k) {
      b->SetJointTorques(Pd(b->GetState(), target));
      SteadyPelvis(*b);
      b->Step();
      // forces averaged over the millisecond (comparable across steps)
      const ContactReport c = b->Contacts();
      for (int p = 0; p < kNumPads; ++p) mean.pad_force_N[p] += c.pad_force_N[p] / per_ms;
      mean.seat_force_N += c.seat_force_N / per_ms;
    }
    trace.states.push_back(b->GetState());
    trace.contacts.push_back(mean);
  }
  return trace;
}

// Differences between two traces over the samples [from, to): max |root z|, max |joint angle|
// (rad), and RMS over time of the total pad normal force, of the worst single pad's normal
// force and of the seat normal force (N).
struct TraceDiff {
  double root_z_m = 0.0;
  double q_rad = 0.0;
  double pads_N = 0.0;
  double pad_N = 0.0;
  double seat_N = 0.0;
};

TraceDiff Compare(const Trace& a, const Trace& b, size_t from = 0, size_t to = SIZE_MAX) {
  to = std::min(to, a.states.size());
  TraceDiff d;
  double pads2 = 0.0;
  double seat2 = 0.0;
  std::array<double, kNumPads> pad2{};
  for (size_t t = from; t < to; ++t) {
    d.root_z_m = std::max(d.root_z_m, std::fabs(a.states[t].root_z_m - b.states[t].root_z_m));
    for (int j = 0; j < kNumJoints; ++j) {
      d.q_rad = std::max(d.q_rad, std::fabs(a.states[t].q_rad[j] - b.states[t].q_rad[j]));
    }
    pads2 += std::pow(PadSumZ(a.contacts[t]) - PadSumZ(b.contacts[t]), 2);
    seat2 += std::pow(a.contacts[t].seat_force_N.z() - b.contacts[t].seat_force_N.z(), 2);
    for (int p = 0; p < kNumPads; ++p) {
      pad2[p] += std::pow(a.contacts[t].pad_force_N[p].z() - b.contacts[t].pad_force_N[p].z(), 2);
    }
  }
  const double n = static_cast<double>(to - from);
  d.pads_N = std::sqrt(pads2 / n);
  d.seat_N = std::sqrt(seat2 / n);
  for (double p : pad2) d.pad_N = std::max(d.pad_N, std::sqrt(p / n));
  return d;
}

void Print(const char* what, const TraceDiff& d) {
  std::printf(
      "  %-28s root z %8.3g m  q %8.3g rad  pads %7.3g N  worst pad %7.3g N  seat "
      "%7.3g N\n",
      what, d.root_z_m, d.q_rad, d.pads_N, d.pad_N, d.seat_N);
}

TEST_P(Engine, SeatDropConvergesWithTheStep) {
  // GIVEN the same drop at h, h/2, h/4 WHEN compared THEN the error shrinks with h and the
  // 1 ms error is small against the 20 mm drop
  const Trace t1 = RunMotion(Name(), Motion::kSeatDrop, 0.001, 0.6);
  const Trace t2 = RunMotion(Name(), Motion::kSeatDrop, 0.0005, 0.6);
  const Trace t4 = RunMotion(Name(), Motion::kSeatDrop, 0.00025, 0.6);
  const TraceDiff e1 = Compare(t1, t4);
  const TraceDiff e2 = Compare(t2, t4);
  EXPECT_LT(e2.root_z_m, e1.root_z_m);
  EXPECT_LT(e2.seat_N, e1.seat_N);
  EXPECT_LT(e1.root_z_m, 0.002);
  EXPECT_LT(e1.q_rad, 0.02);
  std::printf("[%s] seat drop, error against h/4:\n", Name().c_str());
  Print("h = 1 ms", e1);
  Print("h = 0.5 ms", e2);
}

TEST_P(Engine, SameInputsGiveBitIdenticalStates) {
  // GIVEN two backends and one reset backend WHEN fed the same inputs THEN identical bits
  const Environment env;
  auto run = [&](PhysicsBackend& b) {
    const BodyState target = SeatedState(Model(), env);
    b.SetState(target);
    std::vector<double> trace;
    for (int k = 0; k < 1500; ++k) {
      BodyState s = b.GetState();
      std::array<double, kNumJoints> tau = Pd(s, target);
      tau[1] += 30.0 * std::sin(0.01 * k);  // something happening
      b.SetJointTorques(tau);
      b.AddExternalForce(0, b.LinkPose(0).translation(), Eigen::Vector3d(20.0, 0.0, 150.0));
      b.Step();
      s = b.GetState();
      trace.insert(trace.end(), {s.root_x_m, s.root_z_m, s.root_pitch_rad});
      trace.insert(trace.end(), s.q_rad.begin(), s.q_rad.end());
      trace.insert(trace.end(), s.qd_radps.begin(), s.qd_radps.end());
      const ContactReport c = b.Contacts();
      for (const Eigen::Vector3d& f : c.pad_force_N) trace.insert(trace.end(), {f.x(), f.z()});
      trace.push_back(c.seat_force_N.z());
    }
    return trace;
  };
  auto a = Make(env);
  auto b = Make(env);
  const std::vector<double> ta = run(*a);
  const std::vector<double> tb = run(*b);
  const std::vector<double> ta2 = run(*a);  // the same backend after SetState
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ta.data(), ta2.data(), ta.size() * sizeof(double)));
}

// Quiet standing with the feet flat and the ankles at ankle_rad (a forward lean for > 0),
// joints PD-held, no chair: per-pad forces and the COP averaged over the last 0.5 s of 2 s.
struct StandingForces {
  double total_z_N = 0.0;
  std::array<double, kNumPads> pad_z_N{};
  double cop_x_m = 0.0;  // from the pad forces and the pads' positions
  double com_x_m = 0.0;
};

StandingForces Stand(const std::string& engine, double ankle_rad) {
  const Environment env = NoChair();
  auto b = MakeBackend(engine, Model(), env, BackendOptions{});
  const BodyState target = FeetFlatState(Model(), env, {0.0, 0.0, ankle_rad});
  b->SetState(target);
  StandingForces out;
  double cop_moment = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    SteadyPelvis(*b);
    b->Step();
    if (k < 1500) continue;
    const ContactReport c = b->Contacts();
    for (int pad = 0; pad < kNumPads; ++pad) {
      out.total_z_N += c.pad_force_N[pad].z();
      out.pad_z_N[pad] += c.pad_force_N[pad].z();
      const int foot = Model().FindLink(pad < 3 ? "foot_l" : "foot_r");
      for (const Collider& col : Model().links[foot].colliders) {
        if (col.pad_index == pad) {
          cop_moment += c.pad_force_N[pad].z() * (b->LinkPose(foot) * col.position_m).x();
        }
      }
    }
    out.com_x_m += b->CenterOfMass().x();
    ++n;
  }
  out.cop_x_m = cop_moment / out.total_z_N;
  out.total_z_N /= n;
  for (double& f : out.pad_z_N) f /= n;
  out.com_x_m /= n;
  return out;
}

TEST_P(Engine, LeaningForwardMovesTheLoadToTheToes) {
  // GIVEN the whole body leaning forward 5 deg over the ankles WHEN settled THEN the COP
  // follows the COM forward (moment balance) and the toe pads take load they had not upright
  const StandingForces upright = Stand(Name(), 0.0);
  const StandingForces lean = Stand(Name(), 5.0 * kPi / 180.0);
  const double mg = Model().TotalMass() * 9.81;
  EXPECT_NEAR(lean.total_z_N, mg, 0.01 * mg);
  EXPECT_NEAR(lean.cop_x_m, lean.com_x_m, 0.002);
  EXPECT_GT(lean.com_x_m, upright.com_x_m + 0.05);
  for (int side = 0; side < 2; ++side) {
    EXPECT_GT(lean.pad_z_N[side * 3 + 0], upright.pad_z_N[side * 3 + 0] + 20.0);  // toe
    EXPECT_LT(lean.pad_z_N[side * 3 + 2], upright.pad_z_N[side * 3 + 2] - 50.0);  // heel
  }
  std::printf("[%s] 5 deg lean: COP %.4f m vs COM %.4f m (upright %.4f / %.4f)\n",
              Name().c_str(), lean.cop_x_m, lean.com_x_m, upright.cop_x_m, upright.com_x_m);
}

TEST_P(Engine, ExternalForceActsAtItsPoint) {
  // GIVEN zero gravity, a pinned root and a 30 N force on a point under the left toe (up and
  // back) WHEN each joint of that leg supplies minus the force's moment about it, by hand
  // THEN nothing moves (the force acts at its point, not at the link CoM); without the force
  // the same torques move the leg (the check has teeth)
  Environment env = NoChair();
  env.gravity_mps2 = 0.0;
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = Make(env, opt);
  BodyState s;
  s.root_z_m = 1.2;
  s.q_rad = {0.4, 0.7, 0.2, 0.0, 0.0, 0.0};
  const std::vector<Eigen::Isometry3d> poses = ForwardKinematics(Model(), s);
  const int foot = Model().FindLink("foot_l");
  const Eigen::Vector3d point = poses[foot] * Eigen::Vector3d(0.18, 0.0, -0.06);
  const Eigen::Vector3d force(-10.0, 0.0, 28.0);
  std::array<double, kNumJoints> tau{};
  for (const char* name : {"thigh_l", "shank_l", "foot_l"}) {  // the foot is distal to all
    const int link = Model().FindLink(name);
    const Eigen::Vector3d moment = (point - poses[link].translation()).cross(force);
    const Eigen::Vector3d axis_W = poses[link].linear() * Model().links[link].axis;
    tau[Model().links[link].joint_index] = -axis_W.dot(moment);
  }
  for (double scale : {1.0, 0.0}) {
    b->SetState(s);
    for (int k = 0; k < 300; ++k) {
      b->SetJointTorques(tau);
      b->AddExternalForce(foot, point, scale * force);
      b->Step();
    }
    double drift = 0.0;
    for (int j = 0; j < 3; ++j) {
      drift = std::max(drift, std::fabs(b->GetState().q_rad[j] - s.q_rad[j]));
    }
    if (scale == 1.0) {
      EXPECT_LT(drift, 1e-6);
    } else {
      EXPECT_GT(drift, 1e-2);
    }
  }
}

// The body lying on its back, joints PD-held, on a floor tilted by incline_rad (gravity
// g cos(theta) into the floor and g sin(theta) along +x on every link's CoM: the incline in
// its own frame). After 0.5 s of settling without the tilt, 1 s on the incline: the COM's
// x velocity at 0.5 s and 1 s of it, and how far it moved.
struct InclineRun {
  double v_half_mps = 0.0;
  double v_end_mps = 0.0;
  double travel_m = 0.0;
};

InclineRun OnIncline(const std::string& engine, double incline_rad) {
  const double g = 9.81;
  Environment env = NoChair();
  env.gravity_mps2 = g * std::cos(incline_rad);
  auto b = MakeBackend(engine, Model(), env, BackendOptions{});
  BodyState lying;
  lying.root_pitch_rad = -kPi / 2;
  lying.root_z_m = 0.20;  // the suit's box on the back just above the floor
  b->SetState(lying);
  const auto com_velocity_x = [&] {
    double p = 0.0;
    for (size_t i = 0; i < Model().links.size(); ++i) {
      const int link = static_cast<int>(i);
      const Eigen::Vector3d v =
          b->LinkLinearVelocity(link) +
          b->LinkAngularVelocity(link).cross(b->LinkPose(link).linear() * Model().links[i].com_m);
      p += Model().links[i].mass_kg * v.x();
    }
    return p / Model().TotalMass();
  };
  InclineRun out;
  double x0 = 0.0;
  for (int k = 0; k < 1500; ++k) {
    b->SetJointTorques(Pd(b->GetState(), lying));
    if (k < 500) {
      SteadyPelvis(*b, 500.0);  // settle onto the floor, then let go
    } else {
      for (size_t i = 0; i < Model().links.size(); ++i) {
        const int link = static_cast<int>(i);
        b->AddExternalForce(link, b->LinkPose(link) * Model().links[i].com_m,
                            Eigen::Vector3d(Model().links[i].mass_kg * g * std::sin(incline_rad),
                                            0.0, 0.0));
      }
    }
    b->Step();
    if (k == 499) x0 = b->CenterOfMass().x();
    if (k == 999) out.v_half_mps = com_velocity_x();
  }
  out.v_end_mps = com_velocity_x();
  out.travel_m = b->CenterOfMass().x() - x0;
  return out;
}

TEST_P(Engine, ABodyOnAnInclineSticksOrSlidesPerItsFriction) {
  // GIVEN mu = 0.6 (tan 31 deg) between every collider and the floor
  const double mu = NoChair().foot_floor.friction;
  const double g = 9.81;
  // WHEN the floor is tilted 20 deg (tan 0.36 < mu) THEN the body stays where it lies (it
  // shifts < 2 mm as the compliant contacts take the new load, then stands still)
  const InclineRun stick = OnIncline(Name(), 20.0 * kPi / 180.0);
  EXPECT_LT(std::fabs(stick.v_half_mps), 1e-3);
  EXPECT_LT(std::fabs(stick.v_end_mps), 1e-3);
  EXPECT_LT(std::fabs(stick.travel_m), 2e-3);
  // WHEN tilted 40 deg (tan 0.84 > mu) THEN it slides with a = g (sin - mu cos), within 2 %
  const double theta = 40.0 * kPi / 180.0;
  const InclineRun slide = OnIncline(Name(), theta);
  const double a_expected = g * (std::sin(theta) - mu * std::cos(theta));
  const double a = (slide.v_end_mps - slide.v_half_mps) / 0.5;
  EXPECT_NEAR(a, a_expected, 0.02 * a_expected);
  EXPECT_GT(slide.travel_m, 0.5 * a_expected * 0.9 * 0.9);
  std::printf(
      "[%s] incline: 20 deg: v %.2g m/s, moved %.2g m; 40 deg: a %.4f m/s^2 vs g (sin - mu cos) "
      "%.4f (%+.2f %%), moved %.3f m\n",
      Name().c_str(), stick.v_end_mps, stick.travel_m, a, a_expected,
      100.0 * (a - a_expected) / a_expected, slide.travel_m);
}

// One second of the clinical-trial plant (devices, noise, passive legs, patient) with the
// motors off, recorded as trace rows, for a seed.
std::vector<TraceRow> PlantTrace(const std::string& engine, uint64_t seed) {
  Scenario sc = LoadScenario(HALEMU_WORLDS_DIR "/clinical-trial.yaml");
  sc.seed = seed;
  sc.start.settle_s = 0.2;
  Plant plant(sc, engine);
  std::vector<TraceRow> rows;
  for (int k = 0; k < 1000; ++k) {
    plant.Advance();
    rows.push_back(MakeTraceRow(plant.Truth(), plant.Measurements(), ExternalSignals{}));
  }
  return rows;
}

TEST_P(Engine, SameSeedGivesTheSameTrace) {
  // GIVEN the same scenario and seed twice WHEN run through the whole plant THEN every trace
  // line is the same byte for byte; another seed draws other sensor noise over the same truth
  const std::vector<TraceRow> a = PlantTrace(Name(), 1);
  const std::vector<TraceRow> b = PlantTrace(Name(), 1);
  const std::vector<TraceRow> c = PlantTrace(Name(), 2);
  ASSERT_EQ(a.size(), b.size());
  int noise_differs = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(TraceCsvLine(a[k]), TraceCsvLine(b[k])) << "row " << k;
    EXPECT_EQ(a[k].theta_true_rad, c[k].theta_true_rad) << "row " << k;
    if (a[k].frf_N != c[k].frf_N) ++noise_differs;
  }
  EXPECT_GT(noise_differs, 500);
}

INSTANTIATE_TEST_SUITE_P(AllEngines, Engine, ::testing::Values("bullet", "ode", "mujoco"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param);
                         });

TEST(PhysicsEngines, UnknownEngineNamesTheAllowedOnes) {
  try {
    MakeBackend("havok", Model(), Environment{}, BackendOptions{});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bullet"), std::string::npos) << what;
    EXPECT_NE(what.find("ode"), std::string::npos) << what;
    EXPECT_NE(what.find("mujoco"), std::string::npos) << what;
    EXPECT_NE(what.find("havok"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace halemu::emu

namespace halemu::emu {
namespace {

// Cross-engine comparison. Both engines discretise the same continuous model (same masses,
// same contact spring-damper through ERP/CFM, same friction coefficient) with first-order
// time stepping, so each one's distance to the continuous solution is ~ 2 |x(h) - x(h/2)|
// (Richardson: x(h) - x* ~ C h); two engines that both solve that model differ by at most the
// sum. The tolerance of every quantity is therefore 2 (e_bullet + e_ode), e = that engine's own
// dt vs dt/2 difference of the quantity over the same window, plus a floor for what the step
// size does not control: the iterative solvers' residual in the statically indeterminate
// rest states (both stop after a fixed iteration count). The floor is the static accuracy
// every engine is held to above (weight on the pads within 1 % of m g, i.e. +-0.5 % each):
// 0.005 m g on forces, that force over the chair stiffness on the root height, and 1e-4 rad.
struct CrossResult {
  TraceDiff e_bullet, e_ode, cross;
};

TraceDiff Tolerance(const CrossResult& r) {
  const Environment env;
  const double force_floor_N = 0.005 * Model().TotalMass() * env.gravity_mps2;  // ~4.1 N
  TraceDiff t;
  t.root_z_m = 2.0 * (r.e_bullet.root_z_m + r.e_ode.root_z_m) +
               force_floor_N / env.body_chair.stiffness_N_per_m;  // ~0.08 mm
  t.q_rad = 2.0 * (r.e_bullet.q_rad + r.e_ode.q_rad) + 1e-4;
  t.pads_N = 2.0 * (r.e_bullet.pads_N + r.e_ode.pads_N) + force_floor_N;
  t.pad_N = 2.0 * (r.e_bullet.pad_N + r.e_ode.pad_N) + force_floor_N;
  t.seat_N = 2.0 * (r.e_bullet.seat_N + r.e_ode.seat_N) + force_floor_N;
  return t;
}

struct Window {
  const char* name;
  size_t from, to;  // samples (ms)
};

// Runs the motion in two engines at h = 1 ms and 0.5 ms, prints and checks each window (the
// names e_bullet / e_ode of CrossResult stand for the first and the second engine).
void ExpectEnginesAgree(Motion motion, double duration_s, const std::vector<Window>& windows,
                        const std::string& a = "bullet", const std::string& b = "ode") {
  const Trace a1 = RunMotion(a, motion, 0.001, duration_s);
  const Trace a2 = RunMotion(a, motion, 0.0005, duration_s);
  const Trace b1 = RunMotion(b, motion, 0.001, duration_s);
  const Trace b2 = RunMotion(b, motion, 0.0005, duration_s);
  for (const Window& w : windows) {
    const CrossResult r{Compare(a1, a2, w.from, w.to), Compare(b1, b2, w.from, w.to),
                        Compare(a1, b1, w.from, w.to)};
    const TraceDiff tol = Tolerance(r);
    std::printf("%s (h = 1 ms):\n", w.name);
    Print((a + " dt vs dt/2").c_str(), r.e_bullet);
    Print((b + " dt vs dt/2").c_str(), r.e_ode);
    Print((a + " vs " + b).c_str(), r.cross);
    Print("tolerance", tol);
    EXPECT_LE(r.cross.root_z_m, tol.root_z_m) << w.name;
    EXPECT_LE(r.cross.q_rad, tol.q_rad) << w.name;
    EXPECT_LE(r.cross.pads_N, tol.pads_N) << w.name;
    EXPECT_LE(r.cross.pad_N, tol.pad_N) << w.name;
    EXPECT_LE(r.cross.seat_N, tol.seat_N) << w.name;
  }
}

TEST(CrossEngine, StandUpAgreesWithinEachEnginesOwnStepError) {
  // GIVEN the PD pulling the body up from a slight crouch to standing, 1 s, no chair
  // THEN joint angles, root height and every pad's force agree within the tolerance
  ExpectEnginesAgree(Motion::kStandUp, 1.0,
                     {{"stand-up 0-300 ms (motion)", 0, 300},
                      {"stand-up 500-1000 ms (standing rest)", 500, 1000}});
}

TEST(CrossEngine, SeatDropAgreesWithinEachEnginesOwnStepError) {
  // GIVEN the 2 cm drop onto the chair, 1 s THEN the impact and the seated rest agree within
  // the tolerance (the seated load split is statically indeterminate through stiction; its
  // engine spread is printed and documented in docs/model.md)
  ExpectEnginesAgree(Motion::kSeatDrop, 1.0,
                     {{"seat drop 0-300 ms (impact)", 0, 300},
                      {"seat drop 700-1000 ms (seated rest)", 700, 1000}});
}

TEST(CrossEngine, MujocoStandUpAgreesWithBulletWithinEachEnginesOwnStepError) {
  // GIVEN the same stand-up in Bullet and MuJoCo (its contact law mapped to solref/solimp,
  // docs/engines.md) THEN they agree within the same tolerance rule as Bullet and ODE
  ExpectEnginesAgree(Motion::kStandUp, 1.0,
                     {{"stand-up 0-300 ms (motion)", 0, 300},
                      {"stand-up 500-1000 ms (standing rest)", 500, 1000}},
                     "bullet", "mujoco");
}

TEST(CrossEngine, MujocoSeatDropAgreesWithBulletWithinEachEnginesOwnStepError) {
  ExpectEnginesAgree(Motion::kSeatDrop, 1.0,
                     {{"seat drop 0-300 ms (impact)", 0, 300},
                      {"seat drop 700-1000 ms (seated rest)", 700, 1000}},
                     "bullet", "mujoco");
}

TEST(CrossEngine, TheSeatedToleranceCatchesAWrongContactLaw) {
  // GIVEN ODE with the chair twice as stiff as Bullet's (a wrong ERP/CFM mapping would do
  // this) THEN the seated-rest root height differs by more than the tolerance: the check
  // has teeth
  const Trace b1 = RunMotion("bullet", Motion::kSeatDrop, 0.001, 1.0);
  const Trace b2 = RunMotion("bullet", Motion::kSeatDrop, 0.0005, 1.0);
  const Trace o1 = RunMotion("ode", Motion::kSeatDrop, 0.001, 1.0);
  const Trace o2 = RunMotion("ode", Motion::kSeatDrop, 0.0005, 1.0);
  const Trace wrong = RunMotion("ode", Motion::kSeatDrop, 0.001, 1.0, 2.0);
  const CrossResult r{Compare(b1, b2, 700, 1000), Compare(o1, o2, 700, 1000),
                      Compare(b1, wrong, 700, 1000)};
  EXPECT_GT(r.cross.root_z_m, Tolerance(r).root_z_m);
  std::printf("chair 2x stiffer in ode: root z differs %.3g m, tolerance %.3g m\n",
              r.cross.root_z_m, Tolerance(r).root_z_m);
}

}  // namespace
}  // namespace halemu::emu
