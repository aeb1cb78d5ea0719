// SPDX-License-Identifier: MIT
// The floating (6-DOF) root of issue 18's engine foundation (BackendOptions.root =
// RootJoint::kFloating), against independent truths: the model's kinematics under a 3-D root
// pose, the planar model (a sagittal start under sagittal inputs must stay the planar
// solution), and the conservation of linear and angular momentum and energy of a body
// tumbling in zero gravity. Parameterised over the engines (all three have a floating root).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "halemu/emu/body.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {
namespace {

const BodyModel& Model() {
  static const BodyModel model = LoadBodyModel(BuildBodyUrdf(DefaultBodyParams()), "default");
  return model;
}

BackendOptions Floating(double h_s = 0.001) {
  BackendOptions opt;
  opt.h_s = h_s;
  opt.root = RootJoint::kFloating;
  return opt;
}

// Link poses of a 3-D state by hand: the root isometry times the model's kinematics with the
// root at the origin.
std::vector<Eigen::Isometry3d> Kinematics(const FloatingState& s) {
  BodyState joints;
  joints.q_rad = s.q_rad;
  std::vector<Eigen::Isometry3d> poses = ForwardKinematics(Model(), joints);
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.linear() = s.root_orientation.normalized().toRotationMatrix();
  root.translation() = s.root_position_m;
  for (Eigen::Isometry3d& p : poses) p = root * p;
  return poses;
}

// Linear momentum, angular momentum about the whole-body COM and kinetic energy through the
// interface (each link: m v_com, I_W w + m (c - c_body) x v_com).
struct Motion {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  double kinetic_J = 0.0;
};

Motion MotionOf(const PhysicsBackend& b) {
  Motion out;
  const Eigen::Vector3d com = b.CenterOfMass();
  for (size_t i = 0; i < Model().links.size(); ++i) {
    const int link = static_cast<int>(i);
    const Link& l = Model().links[i];
    const Eigen::Isometry3d pose = b.LinkPose(link);
    const Eigen::Vector3d w = b.LinkAngularVelocity(link);
    const Eigen::Vector3d c = pose * l.com_m;
    const Eigen::Vector3d v = b.LinkLinearVelocity(link) + w.cross(pose.linear() * l.com_m);
    const Eigen::Matrix3d inertia_W = pose.linear() * l.inertia_kgm2 * pose.linear().transpose();
    out.p += l.mass_kg * v;
    out.l += inertia_W * w + l.mass_kg * (c - com).cross(v);
    out.kinetic_J += 0.5 * l.mass_kg * v.squaredNorm() + 0.5 * w.dot(inertia_W * w);
  }
  return out;
}

FloatingState Tumbling() {
  FloatingState s;
  s.root_position_m = Eigen::Vector3d(0.1, -0.2, 1.5);
  s.root_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  s.root_velocity_mps = Eigen::Vector3d(0.3, 0.2, -0.1);
  s.root_angular_velocity_radps = Eigen::Vector3d(0.8, 0.5, -0.6);
  s.q_rad = {0.3, 0.5, 0.1, -0.2, 0.3, 0.0};
  return s;
}

class FloatingRoot : public ::testing::TestWithParam<const char*> {
 protected:
  std::unique_ptr<PhysicsBackend> Make(Environment env, BackendOptions opt = Floating()) const {
    return MakeBackend(GetParam(), Model(), env, opt);
  }
};

TEST_P(FloatingRoot, ThreeDimensionalStatesReadBackAndMatchTheModelKinematics) {
  // GIVEN random 3-D states WHEN teleported THEN they read back, every link frame is the
  // model's kinematics under the root pose, and the link velocities are its finite differences
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Environment env;
  env.chair_present = false;
  auto b = Make(env);
  for (int trial = 0; trial < 5; ++trial) {
    FloatingState s;
    s.root_position_m = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 1.0 + 0.2 * u(rng));
    s.root_orientation = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.8 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    s.root_velocity_mps = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.root_angular_velocity_radps = Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (int j = 0; j < kNumJoints; ++j) {
      s.q_rad[j] = 0.8 * u(rng);
      s.qd_radps[j] = u(rng);
    }
    b->SetFloatingState(s);
    const FloatingState got = b->GetFloatingState();
    EXPECT_LT((got.root_position_m - s.root_position_m).norm(), 1e-12);
    EXPECT_LT(got.root_orientation.angularDistance(s.root_orientation), 1e-12);
    EXPECT_LT((got.root_velocity_mps - s.root_velocity_mps).norm(), 1e-12);
    EXPECT_LT((got.root_angular_velocity_radps - s.root_angular_velocity_radps).norm(), 1e-12);
    for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(got.q_rad[j], s.q_rad[j], 1e-12);
    const std::vector<Eigen::Isometry3d> fk = Kinematics(s);
    for (int i = 0; i < static_cast<int>(fk.size()); ++i) {
      EXPECT_TRUE(b->LinkPose(i).isApprox(fk[i], 1e-9)) << Model().links[i].name;
    }
    // velocities: the kinematics a short time ahead along the state's velocity
    const double eps = 1e-7;
    FloatingState ahead = s;
    ahead.root_position_m += eps * s.root_velocity_mps;
    const Eigen::Vector3d rot = eps * s.root_angular_velocity_radps;
    ahead.root_orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(rot.norm(), rot.normalized())) * s.root_orientation;
    for (int j = 0; j < kNumJoints; ++j) ahead.q_rad[j] += eps * s.qd_radps[j];
    const std::vector<Eigen::Isometry3d> fk2 = Kinematics(ahead);
    for (int i = 0; i < static_cast<int>(fk.size()); ++i) {
      const Eigen::Vector3d v = (fk2[i].translation() - fk[i].translation()) / eps;
      EXPECT_LT((b->LinkLinearVelocity(i) - v).norm(), 1e-5) << Model().links[i].name;
      const Eigen::AngleAxisd d(fk2[i].linear() * fk[i].linear().transpose());
      EXPECT_LT((b->LinkAngularVelocity(i) - d.axis() * d.angle() / eps).norm(), 1e-5)
          << Model().links[i].name;
    }
  }
}

TEST_P(FloatingRoot, ASagittalStartUnderSagittalInputsStaysThePlanarSolution) {
  // GIVEN quiet standing under the joints' PD and a forward push on the pelvis, once with the
  // planar root and once with the floating one WHEN run 2 s THEN the floating body never
  // leaves the plane (the body is left-right symmetric) and follows the planar solution
  Environment env;
  env.chair_present = false;
  BackendOptions planar_opt;
  auto planar = Make(env, planar_opt);
  auto floating = Make(env);
  const BodyState target = StandingState(Model(), env);
  planar->SetState(target);
  floating->SetState(target);
  double out_of_plane = 0.0, apart_q = 0.0, apart_root = 0.0;
  for (int k = 0; k < 2000; ++k) {
    for (PhysicsBackend* b : {planar.get(), floating.get()}) {
      const BodyState s = b->GetState();
      // the conformance suite's joint PD (explicit damping: kd h / I < 2 for the foot)
      const double kp[3] = {4000.0, 4000.0, 2000.0};
      const double kd[3] = {200.0, 80.0, 15.0};
      std::array<double, kNumJoints> tau{};
      for (int j = 0; j < kNumJoints; ++j) {
        tau[j] = -kp[j % 3] * (s.q_rad[j] - target.q_rad[j]) - kd[j % 3] * s.qd_radps[j];
      }
      b->SetJointTorques(tau);
      b->AddExternalForce(0, b->LinkPose(0).translation(),
                          Eigen::Vector3d(k < 500 ? 30.0 : 0.0, 0.0, 0.0) -
                              1000.0 * b->LinkLinearVelocity(0));
      b->Step();
    }
    const FloatingState f = floating->GetFloatingState();
    const Eigen::Matrix3d r = f.root_orientation.toRotationMatrix();
    out_of_plane = std::max({out_of_plane, std::fabs(f.root_position_m.y()),
                             std::fabs(f.root_velocity_mps.y()), std::fabs(r(1, 0)),
                             std::fabs(r(1, 2)), std::fabs(f.root_angular_velocity_radps.x()),
                             std::fabs(f.root_angular_velocity_radps.z())});
    const BodyState a = planar->GetState(), c = floating->GetState();
    apart_root = std::max({apart_root, std::fabs(a.root_x_m - c.root_x_m),
                           std::fabs(a.root_z_m - c.root_z_m),
                           std::fabs(a.root_pitch_rad - c.root_pitch_rad)});
    for (int j = 0; j < kNumJoints; ++j) apart_q = std::max(apart_q, std::fabs(a.q_rad[j] - c.q_rad[j]));
  }
  // (MuJoCo: the same formulation, 1e-15 apart; ODE: the floating root steps with dWorldStep,
  // the planar one with QuickStep, whose residual puts them ~4e-6 apart; Bullet: sequential
  // impulses treat the left and right pads in order, so the first steps of the landing on
  // the pads leave a yaw rate of ~4e-7 rad/s that does not grow (1e-8 after 2 s) and does
  // not shrink with more iterations: docs/engines.md, "Floating root on Bullet")
  const double plane_bound = std::string(GetParam()) == "bullet" ? 1e-6 : 1e-9;
  EXPECT_LT(out_of_plane, plane_bound);
  EXPECT_LT(apart_root, 1e-5);
  EXPECT_LT(apart_q, 1e-5);
  std::printf("[%s] floating vs planar, 2 s standing with a push: out of plane %.3g, root %.3g, "
              "joints %.3g rad\n", GetParam(), out_of_plane, apart_root, apart_q);
}

// Largest |E - E0| of the tumbling body in zero gravity, no torques, over 2 s at step h.
double TumbleEnergyError(const std::string& engine, double h) {
  Environment env;
  env.gravity_mps2 = 0.0;
  BackendOptions opt = Floating(h);
  opt.contacts = false;
  auto b = MakeBackend(engine, Model(), env, opt);
  b->SetFloatingState(Tumbling());
  const double e0 = MotionOf(*b).kinetic_J;
  double worst = 0.0;
  for (int k = 0; k < static_cast<int>(std::lround(2.0 / h)); ++k) {
    b->Step();
    worst = std::max(worst, std::fabs(MotionOf(*b).kinetic_J - e0));
  }
  return worst;
}

TEST_P(FloatingRoot, ABodyTumblingInZeroGravityKeepsItsMomentaAndEnergy) {
  // GIVEN no gravity, contacts off, the body tumbling about all three axes with its joints
  // kicked by internal torques WHEN run 1 s THEN its linear momentum and its angular momentum
  // about the COM stay what they were (internal torques cannot change them)
  Environment env;
  env.gravity_mps2 = 0.0;
  BackendOptions opt = Floating();
  opt.contacts = false;
  auto b = Make(env, opt);
  b->SetFloatingState(Tumbling());
  const Motion m0 = MotionOf(*b);
  double dp = 0.0, dl = 0.0, q_range = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double w = std::sin(2.0 * kPi * 1.5 * k * b->TimeStep());
    b->SetJointTorques({8.0 * w, -4.0 * w, 0.3 * w, -6.0 * w, 3.0 * w, -0.2 * w});
    b->Step();
    const Motion m = MotionOf(*b);
    dp = std::max(dp, (m.p - m0.p).norm());
    dl = std::max(dl, (m.l - m0.l).norm());
  }
  for (double q : b->GetFloatingState().q_rad) q_range = std::max(q_range, std::fabs(q));
  EXPECT_GT(q_range, 0.1);  // the joints really moved
  EXPECT_LT(dp, 0.001 * m0.p.norm());
  EXPECT_LT(dl, 0.005 * m0.l.norm());
  // AND without torques the kinetic energy error is bounded and first order in h
  const double e1 = TumbleEnergyError(GetParam(), 0.001);
  const double e2 = TumbleEnergyError(GetParam(), 0.0005);
  EXPECT_LT(e1, 0.01 * m0.kinetic_J);
  EXPECT_NEAR(e2 / e1, 0.5, 0.15);
  std::printf("[%s] zero-g tumble 1 s: |dp| %.3g of %.3g N s, |dL| %.3g of %.3g N m s; no torques "
              "2 s: |dE| %.3g J at 1 ms of %.3g J (ratio h/2 %.2f)\n",
              GetParam(), dp, m0.p.norm(), dl, m0.l.norm(), e1, m0.kinetic_J, e2 / e1);
}

INSTANTIATE_TEST_SUITE_P(EnginesWithAFloatingRoot, FloatingRoot,
                         ::testing::Values("bullet", "ode", "mujoco"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param);
                         });

TEST(FloatingRootOption, PlanarBackendsHaveNoFloatingState) {
  for (const char* engine : {"bullet", "ode", "mujoco"}) {
    auto b = MakeBackend(engine, Model(), Environment{}, BackendOptions{});
    EXPECT_THROW(b->GetFloatingState(), std::logic_error) << engine;
    EXPECT_THROW(b->SetFloatingState(FloatingState{}), std::logic_error) << engine;
  }
}

}  // namespace
}  // namespace halemu::emu
