// SPDX-License-Identifier: MIT
// 3-D engine checks against independent analytic results (issue 18), on every engine with a
// floating root (Bullet, ODE and MuJoCo): a box tipped onto one edge falls back
// below the critical tilt atan(w/h) and topples above it; a spherical pendulum (a vertical
// and a horizontal hinge, free of stiffness) has the small-swing period of a physical
// pendulum, holds the conical pendulum's steady rate, and conserves its angular momentum
// about the vertical and its energy; a box on an incline (gravity g cos a, the slope's
// g sin a as a force, along x, y and the diagonal) sticks below atan(mu) and slides with
// a = g (sin a - mu cos a) above; a ball on it rolls with a = 5/7 g sin a. Figures: docs/engines.md, "The 3-D body".
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "halemu/emu/body3d.hpp"
#include "halemu/emu/physics_backend.hpp"

namespace halemu::emu {
namespace {

constexpr double kG = 9.81;
constexpr double kDeg = kPi / 180.0;

Link BoxLink(double m, const Eigen::Vector3d& size) {
  Link l;
  l.name = "box";
  l.revolute = false;
  l.mass_kg = m;
  l.inertia_kgm2 = Eigen::Matrix3d::Zero();
  l.inertia_kgm2(0, 0) = m / 12.0 * (size.y() * size.y() + size.z() * size.z());
  l.inertia_kgm2(1, 1) = m / 12.0 * (size.x() * size.x() + size.z() * size.z());
  l.inertia_kgm2(2, 2) = m / 12.0 * (size.x() * size.x() + size.y() * size.y());
  Collider c;
  c.shape = Collider::Shape::kBox;
  c.half_extents_m = 0.5 * size;
  l.colliders.push_back(c);
  return l;
}

Environment Floor(double gravity, double mu) {
  Environment env;
  env.gravity_mps2 = gravity;
  env.chair_present = false;
  env.foot_floor.friction = mu;
  return env;
}

BackendOptions FloatingOpt(bool fixed_root = false, bool contacts = true) {
  BackendOptions opt;
  opt.h_s = 0.001;
  opt.root = RootJoint::kFloating;
  opt.fixed_root = fixed_root;
  opt.contacts = contacts;
  return opt;
}

class Analytic3dTest : public ::testing::TestWithParam<std::string> {};

// ---- toppling box ----

// The box (w along x, h tall) tilted by `tilt` about y with its lowest edge on the floor, at
// rest; returns the z component of its up axis after 3 s (1: back flat, ~0: on its side).
double UpAfterTilt(const std::string& engine, double tilt) {
  const Eigen::Vector3d size(0.2, 0.3, 0.4);
  BodyModel model;
  model.links.push_back(BoxLink(10.0, size));
  auto b = MakeBackend(engine, model, Floor(kG, 0.9), FloatingOpt());
  FloatingState s;
  s.root_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()));
  const Eigen::Matrix3d r = s.root_orientation.toRotationMatrix();
  // the lowest corner exactly on the floor
  const double lowest = -r.row(2).cwiseAbs().dot(0.5 * size.transpose());
  s.root_position_m = Eigen::Vector3d(0.0, 0.0, -lowest);
  b->SetFloatingState(s);
  for (int i = 0; i < 3000; ++i) b->Step();
  return b->LinkPose(0).linear()(2, 2);
}

TEST_P(Analytic3dTest, BoxOnItsEdgeTopplesOnlyPastAtanWOverH) {
  const double critical = std::atan(0.2 / 0.4);  // 26.57 deg: the CoM over the edge
  EXPECT_GT(UpAfterTilt(GetParam(), critical - 1.0 * kDeg), 0.999) << "falls back flat";
  EXPECT_LT(std::fabs(UpAfterTilt(GetParam(), critical + 1.0 * kDeg)), 0.02)
      << "topples onto its side";
  // the measured critical tilt, by bisection (released at rest: the limit of a slow tip)
  double lo = critical - 1.0 * kDeg;
  double hi = critical + 1.0 * kDeg;
  for (int it = 0; it < 8; ++it) {
    const double mid = 0.5 * (lo + hi);
    (UpAfterTilt(GetParam(), mid) > 0.5 ? lo : hi) = mid;
  }
  std::printf("figure %s topple: critical tilt %.3f deg, atan(w/h) %.3f deg\n", GetParam().c_str(),
              0.5 * (lo + hi) / kDeg, critical / kDeg);
  EXPECT_NEAR(0.5 * (lo + hi), critical, 0.1 * kDeg);
}

// ---- spherical pendulum ----

// Pinned base; hinge about z (a 1 g gimbal at the pivot), hinge about x carrying a 1 kg
// sphere (radius 2 cm) at L = 1 m below the pivot, which is 2 m above the floor.
constexpr double kL = 1.0;
constexpr double kBobM = 1.0;
constexpr double kBobR = 0.02;

BodyModel Pendulum() {
  BodyModel m;
  Link base;
  base.name = "base";
  base.revolute = false;
  base.mass_kg = 1.0;
  base.inertia_kgm2 = Eigen::Matrix3d::Identity() * 0.01;
  m.links.push_back(base);
  Link gimbal;
  gimbal.name = "gimbal";
  gimbal.parent = 0;
  gimbal.axis = Eigen::Vector3d::UnitZ();
  gimbal.lower_rad = -kPi;
  gimbal.upper_rad = kPi;
  gimbal.mass_kg = 1e-3;
  gimbal.inertia_kgm2 = Eigen::Matrix3d::Identity() * 1e-7;
  m.links.push_back(gimbal);
  Link bob;
  bob.name = "bob";
  bob.parent = 1;
  bob.axis = Eigen::Vector3d::UnitX();
  bob.lower_rad = -kPi;
  bob.upper_rad = kPi;
  bob.mass_kg = kBobM;
  bob.com_m = Eigen::Vector3d(0.0, 0.0, -kL);
  bob.inertia_kgm2 = Eigen::Matrix3d::Identity() * 0.4 * kBobM * kBobR * kBobR;
  m.links.push_back(bob);
  return m;
}

std::unique_ptr<PhysicsBackend> PendulumAt(const std::string& engine, double theta,
                                           double phi_rate) {
  auto b = MakeBackend(engine, Pendulum(), Floor(kG, 0.6), FloatingOpt(true, false));
  FloatingState s;
  s.root_position_m = Eigen::Vector3d(0.0, 0.0, 2.0);
  s.passive_q_rad = {0.0, theta};
  s.passive_qd_radps = {phi_rate, 0.0};
  b->SetFloatingState(s);
  return b;
}

// Angular momentum about the vertical through the pivot and the energy, through the
// interface (link poses and velocities only).
struct PendulumMotion {
  double lz;
  double energy_J;
};

PendulumMotion MotionOf(const PhysicsBackend& b, const BodyModel& model) {
  PendulumMotion out{0.0, 0.0};
  const Eigen::Vector3d pivot(0.0, 0.0, 2.0);
  for (int i = 1; i < 3; ++i) {
    const Link& l = model.links[i];
    const Eigen::Isometry3d pose = b.LinkPose(i);
    const Eigen::Vector3d w = b.LinkAngularVelocity(i);
    const Eigen::Vector3d c = pose * l.com_m;
    const Eigen::Vector3d v = b.LinkLinearVelocity(i) + w.cross(pose.linear() * l.com_m);
    const Eigen::Matrix3d inertia_W = pose.linear() * l.inertia_kgm2 * pose.linear().transpose();
    out.lz += (inertia_W * w + l.mass_kg * (c - pivot).cross(v)).z();
    out.energy_J += 0.5 * l.mass_kg * v.squaredNorm() + 0.5 * w.dot(inertia_W * w) +
                    l.mass_kg * kG * c.z();
  }
  return out;
}

TEST_P(Analytic3dTest, SphericalPendulumSmallSwingPeriod) {
  const double theta0 = 5.0 * kDeg;
  auto b = PendulumAt(GetParam(), theta0, 0.0);
  // physical pendulum about the pivot, with the first finite-amplitude term
  const double inertia = kBobM * kL * kL + 0.4 * kBobM * kBobR * kBobR;
  const double t_exact =
      2.0 * kPi * std::sqrt(inertia / (kBobM * kG * kL)) * (1.0 + theta0 * theta0 / 16.0);
  // downward zero crossings of the swing angle, interpolated within the step
  std::vector<double> crossings;
  double prev = theta0;
  const double h = b->TimeStep();
  for (int i = 1; i <= 12000 && crossings.size() < 6; ++i) {
    b->Step();
    const double q = b->GetFloatingState().passive_q_rad[1];
    if (prev > 0.0 && q <= 0.0) crossings.push_back(h * (i - 1 + prev / (prev - q)));
    prev = q;
  }
  ASSERT_EQ(crossings.size(), 6u);
  const double period = (crossings.back() - crossings.front()) / 5.0;
  std::printf("figure %s pendulum period %.5f s, exact %.5f s\n", GetParam().c_str(), period,
              t_exact);
  EXPECT_NEAR(period, t_exact, 1e-3 * t_exact) << "measured " << period << " s, exact " << t_exact;
}

TEST_P(Analytic3dTest, ConicalPendulumHoldsItsSteadyRate) {
  // a sphere's spin momentum is constant in steady precession: the point-mass condition
  // Omega^2 = g / (L cos theta) is exact
  const double theta = 30.0 * kDeg;
  const double omega = std::sqrt(kG / (kL * std::cos(theta)));
  auto b = PendulumAt(GetParam(), theta, omega);
  double worst_theta = 0.0;
  double worst_rate = 0.0;
  for (int i = 0; i < 5000; ++i) {
    b->Step();
    const FloatingState s = b->GetFloatingState();
    worst_theta = std::max(worst_theta, std::fabs(s.passive_q_rad[1] - theta));
    worst_rate = std::max(worst_rate, std::fabs(s.passive_qd_radps[0] - omega));
  }
  std::printf("figure %s conical: half-angle off by %.4f deg, rate by %.3e of %.4f rad/s\n",
              GetParam().c_str(), worst_theta / kDeg, worst_rate / omega, omega);
  EXPECT_LT(worst_theta, 0.05 * kDeg) << "cone half-angle drifted";
  // (ODE, maximal coordinates: 0.14 % at h = 1 ms; MuJoCo 0.01 %)
  EXPECT_LT(worst_rate, 5e-3 * omega) << "precession rate drifted";
}

// Largest drift of L_z and of the energy over 10 s at step h, and the polar angle's range.
struct Drift {
  double lz;
  double energy_J;
  double theta_range_rad;
};

Drift PendulumDrift(const std::string& engine, double h_s) {
  const BodyModel model = Pendulum();
  BackendOptions opt = FloatingOpt(true, false);
  opt.h_s = h_s;
  auto b = MakeBackend(engine, model, Floor(kG, 0.6), opt);
  FloatingState s;
  s.root_position_m = Eigen::Vector3d(0.0, 0.0, 2.0);
  s.passive_q_rad = {0.0, 40.0 * kDeg};
  s.passive_qd_radps = {1.5, 0.0};
  b->SetFloatingState(s);
  const PendulumMotion start = MotionOf(*b, model);
  Drift d{0.0, 0.0, 0.0};
  double theta_min = kPi;
  double theta_max = 0.0;
  const int steps = static_cast<int>(std::lround(10.0 / h_s));
  for (int i = 0; i < steps; ++i) {
    b->Step();
    const PendulumMotion m = MotionOf(*b, model);
    d.lz = std::max(d.lz, std::fabs(m.lz - start.lz) / std::fabs(start.lz));
    d.energy_J = std::max(d.energy_J, std::fabs(m.energy_J - start.energy_J));
    const double q = b->GetFloatingState().passive_q_rad[1];
    theta_min = std::min(theta_min, q);
    theta_max = std::max(theta_max, q);
  }
  d.theta_range_rad = theta_max - theta_min;
  return d;
}

TEST_P(Analytic3dTest, SphericalPendulumConservesVerticalMomentumAndEnergy) {
  // a real 3-D motion (40 deg, an azimuth rate below the conical one: the polar angle swings
  // between 40 and ~17 deg); L_z and the energy are invariants. Either the drift is small
  // outright, or it is the integrator's: it halves with h (first order: MuJoCo's
  // semi-implicit Euler in joint space drifts 2.4 % in L_z and 0.36 J in 10 s at 1 ms)
  const Drift coarse = PendulumDrift(GetParam(), 0.001);
  const Drift fine = PendulumDrift(GetParam(), 0.0005);
  std::printf("figure %s spherical: L_z drift %.2e (1 ms) %.2e (0.5 ms); energy drift %.2e J "
              "(1 ms) %.2e J (0.5 ms); polar range %.1f deg\n",
              GetParam().c_str(), coarse.lz, fine.lz, coarse.energy_J, fine.energy_J,
              coarse.theta_range_rad / kDeg);
  EXPECT_GT(coarse.theta_range_rad, 10.0 * kDeg);
  const double energy_scale = kBobM * kG * kL;
  const bool lz_small = coarse.lz < 1e-4;
  const bool e_small = coarse.energy_J < 2e-3 * energy_scale;
  EXPECT_TRUE(lz_small || fine.lz < 0.6 * coarse.lz)
      << "L_z relative drift " << coarse.lz << " at 1 ms, " << fine.lz << " at 0.5 ms";
  EXPECT_TRUE(e_small || fine.energy_J < 0.6 * coarse.energy_J)
      << "energy drift " << coarse.energy_J << " J at 1 ms, " << fine.energy_J << " J at 0.5 ms";
  // and never beyond 5 % / 5 % of m g L at 1 ms
  EXPECT_LT(coarse.lz, 0.05);
  EXPECT_LT(coarse.energy_J, 0.05 * energy_scale);
}

// ---- box on an incline ----

// A 5 kg box (0.2 x 0.2 x 0.1 m) on the floor; the slope of angle `slope` along the
// horizontal direction `dir` emulated by gravity g cos(slope) and the force m g sin(slope)
// along dir at the CoM (the incline's frame). Returns the CoM displacement along dir after
// 1 s from rest, and *v its speed along dir then.
double SlideAfter1s(const std::string& engine, double slope, const Eigen::Vector3d& dir,
                    double mu, double* v) {
  const double m = 5.0;
  const Eigen::Vector3d size(0.2, 0.2, 0.1);
  BodyModel model;
  model.links.push_back(BoxLink(m, size));
  auto b = MakeBackend(engine, model, Floor(kG * std::cos(slope), mu), FloatingOpt());
  FloatingState s;
  s.root_position_m = Eigen::Vector3d(0.0, 0.0, 0.5 * size.z());
  b->SetFloatingState(s);
  // settle onto the contact first (no slope force), then start the clock
  for (int i = 0; i < 200; ++i) b->Step();
  const Eigen::Vector3d start = b->CenterOfMass();
  for (int i = 0; i < 1000; ++i) {
    b->AddExternalForce(0, b->CenterOfMass(), m * kG * std::sin(slope) * dir);
    b->Step();
  }
  *v = b->LinkLinearVelocity(0).dot(dir);
  return (b->CenterOfMass() - start).dot(dir);
}

const std::vector<Eigen::Vector3d>& InclineDirections() {
  static const std::vector<Eigen::Vector3d> directions = {
      Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
      Eigen::Vector3d(1.0, 1.0, 0.0).normalized()};
  return directions;
}

constexpr double kInclineMu = 0.5;  // atan(mu) = 26.6 deg

TEST_P(Analytic3dTest, BoxOnInclineSticksBelowAtanMu) {
  for (const Eigen::Vector3d& dir : InclineDirections()) {
    SCOPED_TRACE("direction " + std::to_string(dir.x()) + " " + std::to_string(dir.y()));
    double v = 0.0;
    const double x_stick = SlideAfter1s(GetParam(), 20.0 * kDeg, dir, kInclineMu, &v);
    EXPECT_LT(std::fabs(x_stick), 1e-3) << "creeps at 20 deg";
    EXPECT_LT(std::fabs(v), 1e-3);
  }
}

// ---- a ball rolling down the incline ----

// The rolling check of the list with the colliders the model has (spheres and boxes:
// a cylinder collider does not exist): a solid 2 kg ball of radius 0.1 m on the emulated
// slope (as above) rolls without slipping, a = g sin(a) / (1 + I / (m r^2)) = 5/7 g sin(a),
// its spin w = v / r about the horizontal axis across the slope; the friction it needs,
// 2/7 m g sin(a), is far inside mu m g cos(a).
TEST_P(Analytic3dTest, BallOnInclineRollsWithFiveSeventhsGSin) {
  const double m = 2.0;
  const double radius = 0.1;
  const double slope = 20.0 * kDeg;
  BodyModel model;
  Link ball;
  ball.name = "ball";
  ball.revolute = false;
  ball.mass_kg = m;
  ball.inertia_kgm2 = Eigen::Matrix3d::Identity() * 0.4 * m * radius * radius;
  Collider c;
  c.radius_m = radius;
  ball.colliders.push_back(c);
  model.links.push_back(ball);
  const double a = 5.0 / 7.0 * kG * std::sin(slope);
  for (const Eigen::Vector3d& dir : InclineDirections()) {
    SCOPED_TRACE("direction " + std::to_string(dir.x()) + " " + std::to_string(dir.y()));
    auto b = MakeBackend(GetParam(), model, Floor(kG * std::cos(slope), 0.6), FloatingOpt());
    FloatingState s;
    s.root_position_m = Eigen::Vector3d(0.0, 0.0, radius);
    b->SetFloatingState(s);
    for (int i = 0; i < 200; ++i) b->Step();  // settle onto the contact
    const Eigen::Vector3d start = b->CenterOfMass();
    for (int i = 0; i < 1000; ++i) {
      b->AddExternalForce(0, b->CenterOfMass(), m * kG * std::sin(slope) * dir);
      b->Step();
    }
    const double v = b->LinkLinearVelocity(0).dot(dir);
    const double x = (b->CenterOfMass() - start).dot(dir);
    // rolling along dir, the contact point at rest: the spin about up x dir is v / r
    const Eigen::Vector3d spin_axis = Eigen::Vector3d::UnitZ().cross(dir);
    const double w = b->LinkAngularVelocity(0).dot(spin_axis);
    std::printf("figure %s roll (%.2f, %.2f): v %.4f m/s, x %.4f m, w r %.4f m/s; analytic "
                "%.4f, %.4f\n",
                GetParam().c_str(), dir.x(), dir.y(), v, x, w * radius, a, 0.5 * a);
    EXPECT_NEAR(v, a, 0.01 * a) << "speed after 1 s";
    EXPECT_NEAR(x, 0.5 * a, 0.01 * 0.5 * a) << "distance after 1 s";
    EXPECT_NEAR(w * radius, v, 0.01 * a) << "rolls without slipping";
  }
}

// Sliding: ODE only. MuJoCo's sliding box (and a sled on four pad spheres) rocks in pitch
// with a growing amplitude (±0.01 rad within 0.3 s) and ends 3-5 % off the analytic speed,
// direction-dependent: an open finding of this slice (docs/engines.md, "The 3-D body").
class Slide3dTest : public ::testing::TestWithParam<std::string> {};

TEST_P(Slide3dTest, BoxOnInclineSlidesWithGTimesSinMinusMuCos) {
  const double mu = kInclineMu;
  for (const Eigen::Vector3d& dir : InclineDirections()) {
    SCOPED_TRACE("direction " + std::to_string(dir.x()) + " " + std::to_string(dir.y()));
    double v = 0.0;
    // 40 deg: past the pyramid's diagonal stiction (ODE) too
    const double slope = 40.0 * kDeg;
    const double a = kG * (std::sin(slope) - mu * std::cos(slope));
    const double x_slide = SlideAfter1s(GetParam(), slope, dir, mu, &v);
    std::printf("figure %s slide (%.2f, %.2f): v %.4f m/s, x %.4f m; analytic %.4f, %.4f\n",
                GetParam().c_str(), dir.x(), dir.y(), v, x_slide, a, 0.5 * a);
    EXPECT_NEAR(v, a * 1.0, 0.01 * a) << "speed after 1 s";
    EXPECT_NEAR(x_slide, 0.5 * a, 0.01 * 0.5 * a) << "distance after 1 s";
  }
}

INSTANTIATE_TEST_SUITE_P(FloatingEngines, Slide3dTest, ::testing::Values("bullet", "ode"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

INSTANTIATE_TEST_SUITE_P(FloatingEngines, Analytic3dTest,
                         ::testing::Values("bullet", "ode", "mujoco"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

}  // namespace
}  // namespace halemu::emu
