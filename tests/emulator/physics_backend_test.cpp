// SPDX-License-Identifier: MIT
// Engine truth for every physics backend (today: Bullet), each against an independent
// reference: static equilibrium (weight on the pads, moment balance, friction balance),
// analytic gravity torques from hand kinematics, the linearised pendulum of the hanging leg,
// energy without damping, dt vs dt/2 convergence, and bit-identical determinism.
#include "halemu/emu/physics_backend.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/body.hpp"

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

// Joint-space PD towards a posture (the test's own controller, not part of the plant).
// Explicit damping needs kd h / I < 2 for the smallest inertia about the joint (the foot's
// ~0.017 kg m^2 about the ankle), hence per-joint gains scaled by a stiffness factor.
std::array<double, kNumJoints> Pd(const BodyState& s, const BodyState& target,
                                  double stiffness = 1.0) {
  const double kp[3] = {4000.0, 4000.0, 2000.0};
  const double kd[3] = {200.0, 80.0, 15.0};
  std::array<double, kNumJoints> tau{};
  for (int j = 0; j < kNumJoints; ++j) {
    tau[j] = -stiffness * kp[j % 3] * (s.q_rad[j] - target.q_rad[j]) - kd[j % 3] * s.qd_radps[j];
  }
  return tau;
}

// A viscous hand on the pelvis (the test's, like a therapist steadying the wearer): damps
// the whole-body sway the joint PD leaves underdamped; vanishes at rest.
void SteadyPelvis(PhysicsBackend& b, double c_Ns_per_m = 2000.0) {
  const Eigen::Vector3d v = b.LinkLinearVelocity(0);
  b.AddExternalForce(0, b.LinkPose(0).translation(), -c_Ns_per_m * v);
}

// Gravity torque each joint must supply to hold a posture still, by hand: for joint j the
// sagittal moment of gravity on its distal subtree about the joint, g * sum m_i (x_i - x_j),
// projected on the joint axis (flexion positive).
std::array<double, kNumJoints> HoldingTorques(const BodyModel& model, const BodyState& s,
                                              double g) {
  const std::vector<Eigen::Isometry3d> poses = ForwardKinematics(model, s);
  std::array<double, kNumJoints> tau{};
  for (size_t j = 1; j < model.links.size(); ++j) {
    double moment_y = 0.0;  // y-moment of gravity on the subtree about joint j
    for (size_t i = j; i < model.links.size(); ++i) {
      // i is in the subtree of j if j is on its parent chain
      int k = static_cast<int>(i);
      while (k > 0 && k != static_cast<int>(j)) k = model.links[k].parent;
      if (k != static_cast<int>(j)) continue;
      const Eigen::Vector3d c = poses[i] * model.links[i].com_m;
      const Eigen::Vector3d r = c - poses[j].translation();
      moment_y += r.x() * model.links[i].mass_kg * g;  // (r x (0,0,-mg))_y = r_x m g
    }
    const double axis_y = (poses[j].linear() * model.links[j].axis).y();
    tau[model.links[j].joint_index] = -axis_y * moment_y;
  }
  return tau;
}

double PadSumZ(const ContactReport& c) {
  double f = 0.0;
  for (const Eigen::Vector3d& p : c.pad_force_N) f += p.z();
  return f;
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

TEST(PhysicsBackend, UnknownEngineNamesTheAllowedOnes) {
  try {
    MakeBackend("havok", Model(), Environment{}, BackendOptions{});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bullet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("havok"), std::string::npos) << e.what();
  }
  BackendOptions bad;
  bad.h_s = 0.0;
  EXPECT_THROW(MakeBackend("bullet", Model(), Environment{}, bad), std::runtime_error);
}

TEST(PhysicsBackend, LinkPosesAndStateMatchTheModelKinematics) {
  // GIVEN random states WHEN teleported THEN the engine's link frames are the model's FK
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (bool fixed : {false, true}) {
    BackendOptions opt;
    opt.fixed_root = fixed;
    auto b = MakeBackend("bullet", Model(), NoChair(), opt);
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
      EXPECT_NEAR(got.root_z_m, s.root_z_m, 1e-12);
      EXPECT_NEAR(got.root_pitch_rate_radps, s.root_pitch_rate_radps, 1e-12);
      for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(got.qd_radps[j], s.qd_radps[j], 1e-12);
      const std::vector<Eigen::Isometry3d> fk = ForwardKinematics(Model(), s);
      for (int i = 0; i < static_cast<int>(fk.size()); ++i) {
        EXPECT_TRUE(b->LinkPose(i).isApprox(fk[i], 1e-9)) << "link " << Model().links[i].name;
      }
      EXPECT_TRUE(b->CenterOfMass().isApprox(KinematicCenterOfMass(Model(), s), 1e-9));
      // velocities: finite difference of the FK along the state's velocity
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

TEST(PhysicsBackend, QuietStandingPutsTheWeightOnThePads) {
  // GIVEN the body standing on its pads, joints held by a PD, no chair
  const Environment env = NoChair();
  auto b = MakeBackend("bullet", Model(), env, BackendOptions{});
  const BodyState target = StandingState(Model(), env);
  b->SetState(target);
  // WHEN it settles (2 s) and we average the last 0.5 s
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  double left = 0.0;
  double cop_moment = 0.0;
  double com_x = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    SteadyPelvis(*b);
    b->Step();
    if (k >= 1500) {
      const ContactReport c = b->Contacts();
      for (int pad = 0; pad < kNumPads; ++pad) {
        total += c.pad_force_N[pad];
        if (pad < 3) left += c.pad_force_N[pad].z();
        // pad centre x in the world (moment balance about y)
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
      ++n;
    }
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
  std::printf("quiet standing: pads %.2f N vs m g %.2f N (%.3f %%), left share %.4f\n", total.z(),
              mg, 100.0 * (total.z() - mg) / mg, left / total.z());
}

TEST(PhysicsBackend, FrictionHoldsAHorizontalPush) {
  // GIVEN quiet standing WHEN a 40 N forward push acts on the pelvis CoM height
  const Environment env = NoChair();
  auto b = MakeBackend("bullet", Model(), env, BackendOptions{});
  const BodyState target = StandingState(Model(), env);
  b->SetState(target);
  Eigen::Vector3d pads = Eigen::Vector3d::Zero();
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    b->SetJointTorques(Pd(b->GetState(), target));
    const Eigen::Vector3d damper = -2000.0 * b->LinkLinearVelocity(0);
    SteadyPelvis(*b);
    const Eigen::Vector3d point = b->LinkPose(0) * Eigen::Vector3d(0.0, 0.0, 0.1);
    b->AddExternalForce(0, point, Eigen::Vector3d(40.0, 0.0, 0.0));
    b->Step();
    if (k >= 1500) {
      for (const Eigen::Vector3d& f : b->Contacts().pad_force_N) pads += f;
      applied += damper + Eigen::Vector3d(40.0, 0.0, 0.0);
      ++n;
    }
  }
  pads /= n;
  applied /= n;
  // THEN the floor's friction on the pads balances it (and the body does not slide away)
  EXPECT_NEAR(applied.x(), 40.0, 2.0);
  EXPECT_NEAR(pads.x(), -applied.x(), 0.01 * applied.x());
  EXPECT_NEAR(pads.z(), Model().TotalMass() * env.gravity_mps2, 0.01 * pads.z());
  EXPECT_NEAR(b->GetState().root_x_m, target.root_x_m, 0.05);
}

TEST(PhysicsBackend, SeatedWeightSplitsBetweenSeatAndPads) {
  // GIVEN the seated posture on the chair, joints held WHEN settled THEN seat + pads = m g
  const Environment env;
  auto b = MakeBackend("bullet", Model(), env, BackendOptions{});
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
}

TEST(PhysicsBackend, OtherBodyPartsOnTheFloorAreReported) {
  // GIVEN the body lying on its back (root pitched -90 deg) just penetrating the floor
  const Environment env = NoChair();
  auto b = MakeBackend("bullet", Model(), env, BackendOptions{});
  BodyState s;
  s.root_pitch_rad = -kPi / 2;
  s.root_z_m = 0.12;  // the trunk sphere (r 0.128) touches
  b->SetState(s);
  b->Step();
  const std::vector<std::string>& other = b->Contacts().other_contacts;
  EXPECT_NE(std::find(other.begin(), other.end(), "pelvis"), other.end());
}

TEST(PhysicsBackend, AnalyticGravityTorquesHoldRandomPosturesStill) {
  // GIVEN a pinned root, no contacts, random postures WHEN the hand-computed gravity
  // torques are applied THEN nothing moves; 2 % less torque visibly does
  const double g = 9.81;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = MakeBackend("bullet", Model(), NoChair(), opt);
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
        EXPECT_GT(drift, 1e-3) << "trial " << trial;  // the check has teeth
      }
    }
  }
}

// The hanging left leg (root pinned upright, contacts off) as a linear 3-DOF pendulum:
// equilibrium, mass matrix and gravity stiffness by hand (finite differences of the COM
// kinematics), slowest mode from K v = w^2 M v.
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
  const auto poses0 = ForwardKinematics(model, state_of(q));
  for (int i : links) {
    Eigen::Matrix<double, 3, 3> jv;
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
  (void)poses0;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> modes(hessian(q), mass);
  LegModes out;
  out.q_eq = q;
  out.omega1 = std::sqrt(modes.eigenvalues()[0]);
  out.v1 = modes.eigenvectors().col(0);
  out.v1 /= out.v1.cwiseAbs().maxCoeff();
  return out;
}

TEST(PhysicsBackend, HangingLegSwingsWithTheLinearisedPendulumPeriod) {
  const double g = 9.81;
  BackendOptions opt;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = MakeBackend("bullet", Model(), NoChair(), opt);
  BodyState base;
  base.root_z_m = 1.5;
  const LegModes modes = HangingLegModes(Model(), base, g);
  // GIVEN the slowest mode excited at 0.02 rad WHEN released THEN the hip angle's period
  // (from interpolated upward zero crossings over 5 cycles) is 2 pi / w1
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
  std::printf("hanging leg: period %.5f s vs linearised %.5f s (%.3f %%)\n", period, expected,
              100.0 * (period - expected) / expected);
}

// Largest |E(t) - E(0)| of the undamped left-leg swing (0.6 rad from the hanging
// posture, root pinned, contacts off) over 5 s at step h.
double SwingEnergyError(double h) {
  const double g = 9.81;
  BackendOptions opt;
  opt.h_s = h;
  opt.fixed_root = true;
  opt.contacts = false;
  auto b = MakeBackend("bullet", Model(), NoChair(), opt);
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

TEST(PhysicsBackend, UndampedSwingEnergyDriftIsBoundedAndFirstOrder) {
  // GIVEN no damping at all WHEN the leg swings 5 s THEN the energy error stays below 2 %
  // of the swing energy at h = 1 ms (Bullet's multibody integrator gains energy slowly,
  // ~0.3 %/s of it) and halves with h (first order), so it is integration error, not a
  // modelling leak. The plant's joint damping (0.3-1 N m s/rad) dissipates far more.
  const double e1 = SwingEnergyError(0.001);
  const double e2 = SwingEnergyError(0.0005);
  const double leg_mass =
      Model().links[1].mass_kg + Model().links[2].mass_kg + Model().links[3].mass_kg;
  const double swing = leg_mass * 9.81 * 0.3 * (1.0 - std::cos(0.6));  // m g d (1 - cos)
  EXPECT_LT(e1, 0.02 * swing);
  EXPECT_NEAR(e2 / e1, 0.5, 0.1);
  std::printf(
      "undamped swing 5 s: max |E - E0| = %.4g J at 1 ms (%.2f %% of %.2f J), %.4g J at "
      "0.5 ms\n",
      e1, 100.0 * e1 / swing, swing, e2);
}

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

TEST(PhysicsBackend, ZeroGravityFreeBodyKeepsItsMomentum) {
  // GIVEN no gravity, contacts off, a floating body drifting at 0.3 m/s WHEN only internal
  // joint torques act for 1 s THEN its linear momentum stays M v0 (within 0.1 %)
  Environment env = NoChair();
  env.gravity_mps2 = 0.0;
  BackendOptions opt;
  opt.contacts = false;
  auto b = MakeBackend("bullet", Model(), env, opt);
  BodyState s;
  s.root_z_m = 1.0;
  s.root_vx_mps = 0.3;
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
  std::printf("zero gravity: max |p - p0| = %.3g N s of %.3g N s (max |q| %.2f rad)\n", worst,
              p0.norm(), q_range);
}

// One standard contact motion: the body dropped 2 cm onto the chair, feet on the floor,
// joints PD-held, 0.6 s; returns the root height trajectory sampled every 1 ms.
std::vector<double> SeatDrop(double h) {
  const Environment env;
  BackendOptions opt;
  opt.h_s = h;
  auto b = MakeBackend("bullet", Model(), env, opt);
  BodyState target = SeatedState(Model(), env);
  BodyState s = target;
  s.root_z_m += 0.02;
  b->SetState(s);
  std::vector<double> z;
  const int per_ms = static_cast<int>(std::lround(0.001 / h));
  for (int ms = 0; ms < 600; ++ms) {
    for (int k = 0; k < per_ms; ++k) {
      b->SetJointTorques(Pd(b->GetState(), target));
      SteadyPelvis(*b);
      b->Step();
    }
    z.push_back(b->GetState().root_z_m);
  }
  return z;
}

double MaxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

TEST(PhysicsBackend, SeatDropConvergesWithTheStep) {
  // GIVEN the same drop at h, h/2, h/4 WHEN compared THEN the error shrinks with h and the
  // 1 ms error is small against the 20 mm drop (reported: the cross-engine floor)
  const std::vector<double> z1 = SeatDrop(0.001);
  const std::vector<double> z2 = SeatDrop(0.0005);
  const std::vector<double> z4 = SeatDrop(0.00025);
  const double e1 = MaxDiff(z1, z4);
  const double e2 = MaxDiff(z2, z4);
  EXPECT_LT(e2, e1);
  EXPECT_LT(e1, 0.002);
  std::printf("seat drop: max |z(h) - z(h/4)| = %.3g m at h = 1 ms, %.3g m at 0.5 ms\n", e1, e2);
}

TEST(PhysicsBackend, SameInputsGiveBitIdenticalStates) {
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
  auto a = MakeBackend("bullet", Model(), env, BackendOptions{});
  auto b = MakeBackend("bullet", Model(), env, BackendOptions{});
  const std::vector<double> ta = run(*a);
  const std::vector<double> tb = run(*b);
  const std::vector<double> ta2 = run(*a);  // the same backend after SetState
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ta.data(), ta2.data(), ta.size() * sizeof(double)));
}

}  // namespace
}  // namespace halemu::emu
