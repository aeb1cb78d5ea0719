// SPDX-License-Identifier: MIT
// The 3-D oracle (issue 18) on hand-built geometries: the support polygon of the loaded
// feet's pads (convex hull against shapes whose hull is known by hand), a point's distance
// outside it, the CoM over one foot or beside both, and the fall to the side (pelvis roll).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "halemu/emu/oracle.hpp"
#include "halemu/emu/support_polygon.hpp"

namespace halemu::emu {
namespace {

using V = Eigen::Vector2d;

TEST(SupportPolygon, HullOfASquareWithInnerAndEdgePointsIsItsFourCorners) {
  // GIVEN the corners of a 2 m square, its centre, an edge mid-point and a repeated corner
  const std::vector<V> pts = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {2, 2}};
  // WHEN hulled
  const std::vector<V> hull = ConvexHull(pts);
  // THEN the four corners, counter-clockwise (positive shoelace area = 4 m^2)
  ASSERT_EQ(hull.size(), 4u);
  double area2 = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const V& a = hull[i];
    const V& b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_DOUBLE_EQ(area2 / 2.0, 4.0);
}

TEST(SupportPolygon, DistanceOutsideIsTheDistanceToTheNearestEdgeOrCorner) {
  const std::vector<V> hull = ConvexHull({{0, 0}, {2, 0}, {2, 2}, {0, 2}});
  EXPECT_DOUBLE_EQ(DistanceOutside(hull, {1.0, 1.0}), -1.0);              // centre: 1 m inside
  EXPECT_DOUBLE_EQ(DistanceOutside(hull, {1.0, 0.25}), -0.25);            // near the lower edge
  EXPECT_DOUBLE_EQ(DistanceOutside(hull, {3.0, 1.0}), 1.0);               // 1 m right of it
  EXPECT_NEAR(DistanceOutside(hull, {3.0, 3.0}), std::sqrt(2.0), 1e-15);  // off a corner
  EXPECT_DOUBLE_EQ(DistanceOutside(hull, {2.0, 1.0}), 0.0);               // on an edge: not outside
}

TEST(SupportPolygon, CollinearPointsAreASegmentAndNoPointIsNowhere) {
  const std::vector<V> seg = ConvexHull({{0, 0}, {1, 0}, {3, 0}, {2, 0}});
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_DOUBLE_EQ(DistanceOutside(seg, {1.5, 0.5}), 0.5);
  EXPECT_DOUBLE_EQ(DistanceOutside(seg, {4.0, 0.0}), 1.0);
  EXPECT_TRUE(std::isinf(DistanceOutside(ConvexHull({}), {0.0, 0.0})));
}

/// A 3-D truth standing with the pads of the 3-D trial patient: each foot's toe (18 cm
/// ahead of the ankle, 2 cm medial), ball (13 cm, 2 cm lateral), heel (5 cm behind, on the
/// axis), the ankles at y = +-0.088 m; 340 N on each foot.
PlantTruth Standing3d() {
  PlantTruth t;
  t.body_3d = true;
  const double ankle_y[2] = {0.088, -0.088};
  const double lateral[2] = {1.0, -1.0};  // left foot's lateral side is +y
  const double x[3] = {0.18, 0.13, -0.05}, dy[3] = {-0.02, 0.02, 0.0};
  for (int side = 0; side < 2; ++side) {
    for (int p = 0; p < 3; ++p) {
      t.pad_x_m[side * 3 + p] = x[p];
      t.pad_y_m[side * 3 + p] = ankle_y[side] + lateral[side] * dy[p];
      t.pad_normal_N[side * 3 + p] = 340.0 / 3.0;
    }
  }
  t.sole_load_N = {340.0, 340.0};
  t.support_heel_x_m = -0.05;
  t.support_toe_x_m = 0.18;
  t.com_m = Eigen::Vector3d(0.03, 0.0, 0.9);
  t.pelvis_m = Eigen::Vector3d(0.0, 0.0, 0.88);
  return t;
}

TEST(Oracle3d, TheCentreBetweenBothFeetIsInsideAndBesideThemOutside) {
  PlantTruth t = Standing3d();
  // both feet loaded: the hull spans y from -0.108 (right ball) to +0.108 (left ball)
  EXPECT_EQ(FeetSupportPolygon(t).size(), 6u);  // every pad a corner
  EXPECT_LT(ComOutsideFeet(t), 0.0);
  // the CoM 15 cm to his left, within the A-P span: the nearest hull edge runs from the left
  // ball pad (0.13, 0.108) to the left heel pad (-0.05, 0.088); the distance is to it
  t.com_m.y() = 0.15;
  const V a(0.13, 0.108), b(-0.05, 0.088), p(0.03, 0.15);
  const V ab = b - a;
  const double s = (p - a).dot(ab) / ab.squaredNorm();
  EXPECT_NEAR(ComOutsideFeet(t), (a + s * ab - p).norm(), 1e-12);
  EXPECT_GT(ComOutsideFeet(t), 0.04);
}

TEST(Oracle3d, OnOneFootTheSupportIsThatFootsTriangle) {
  PlantTruth t = Standing3d();
  t.sole_load_N = {680.0, 5.0};  // the right foot off (<= 10 N)
  ASSERT_EQ(FeetSupportPolygon(t).size(), 3u);
  // the CoM at the midline: outside the left foot's triangle (its pads 6.8..10.8 cm left)
  EXPECT_GT(ComOutsideFeet(t), 0.06);
  // over the left foot's ball-heel-toe centroid: inside
  t.com_m.head<2>() = V((0.18 + 0.13 - 0.05) / 3.0, (0.068 + 0.108 + 0.088) / 3.0);
  EXPECT_LT(ComOutsideFeet(t), 0.0);
}

Scenario Judged3d() {
  Scenario s;
  s.wearer.body = WearerSpec::Body::k3d;
  s.pass.com_supported = true;
  s.pass.no_fall = true;
  s.start.posture = StartSpec::Posture::kStanding;
  return s;
}

const Verdict& Find(const std::vector<Verdict>& v, const std::string& name) {
  for (const Verdict& x : v) {
    if (x.name == name) return x;
  }
  ADD_FAILURE() << name;
  return v.front();
}

TEST(Oracle3d, ACoMBesideTheFeetWithinTheirAPSpanIsUnsupported) {
  // GIVEN standing, then 0.2 s with the CoM 15 cm to his left (inside the A-P span the
  // planar rule looks at), the bars unloaded
  Oracle o(Judged3d(), {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44});
  PlantTruth t = Standing3d();
  for (int k = 0; k < 100; ++k) {
    t.t_us += 1000;
    o.Observe(t, 2);
  }
  t.com_m.y() = 0.15;
  for (int k = 0; k < 200; ++k) {
    t.t_us += 1000;
    o.Observe(t, 2);
  }
  // THEN unsupported for the 0.2 s less the 50 ms debounce
  const std::vector<Verdict> v = o.Verdicts();
  EXPECT_FALSE(Find(v, "com_supported").pass);
  EXPECT_NEAR(o.Summary().com_unsupported_s, 0.150, 1.5e-3);
  // AND the same truth on the planar body (no polygon, A-P span only) is supported
  Scenario planar = Judged3d();
  planar.wearer.body = WearerSpec::Body::kPlanar;
  Oracle op(planar, {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44});
  PlantTruth tp = Standing3d();
  tp.body_3d = false;
  tp.com_m.y() = 0.15;
  for (int k = 0; k < 200; ++k) {
    tp.t_us += 1000;
    op.Observe(tp, 2);
  }
  EXPECT_DOUBLE_EQ(op.Summary().com_unsupported_s, 0.0);
}

TEST(Oracle3d, TheBarsHoldHimOnlyThroughTheHandsThatCarry) {
  // GIVEN the CoM 15 cm beside his feet, and the patient's wrench asking 160 N up of the
  // bars (arms), 80 N in each hand: the bars hold him (>= bar_support_N, 100 N)
  Oracle o(Judged3d(), {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44});
  PlantTruth t = Standing3d();
  t.com_m.y() = 0.15;
  t.arms.force_z_N = 160.0;
  t.hand_force_N = {Eigen::Vector3d(0.0, 0.0, 80.0), Eigen::Vector3d(0.0, 0.0, 80.0)};
  for (int k = 0; k < 200; ++k) {
    t.t_us += 1000;
    o.Observe(t, 2);
  }
  EXPECT_DOUBLE_EQ(o.Summary().com_unsupported_s, 0.0);
  // WHEN his left hand lets go (it carries 0 N; the wrench he means is unchanged) for 0.2 s
  t.hand_force_N[0].setZero();
  t.hand_grip[0].state = GripState::kReleased;
  for (int k = 0; k < 200; ++k) {
    t.t_us += 1000;
    o.Observe(t, 2);
  }
  // THEN the right hand's 80 N alone does not hold him: unsupported, less the debounce
  EXPECT_NEAR(o.Summary().com_unsupported_s, 0.150, 1.5e-3);
  // AND a hand pulling back on the front bar counts by its magnitude along x (60 + 45)
  t.hand_force_N[0] = Eigen::Vector3d(-60.0, 0.0, 0.0);
  t.hand_force_N[1] = Eigen::Vector3d(0.0, 0.0, 45.0);
  const double before = o.Summary().com_unsupported_s;
  for (int k = 0; k < 200; ++k) {
    t.t_us += 1000;
    o.Observe(t, 2);
  }
  EXPECT_NEAR(o.Summary().com_unsupported_s, before, 1.5e-3);
}

TEST(Oracle3d, RollingPastTheLimitIsAFallToTheSideOnce) {
  Oracle o(Judged3d(), {-0.35, -0.09, -0.70}, {2.09, 2.36, 0.44});
  PlantTruth t = Standing3d();
  // 19 deg of roll for 0.5 s: no fall; then 25 deg for 0.1 s, back to 0, 25 deg for 10 ms
  const auto run = [&](double roll_deg, int periods) {
    t.pelvis_roll_rad = roll_deg * M_PI / 180.0;
    for (int k = 0; k < periods; ++k) {
      t.t_us += 1000;
      o.Observe(t, 2);
    }
  };
  run(19.0, 500);
  EXPECT_EQ(o.Summary().falls, 0);
  run(-25.0, 100);
  EXPECT_EQ(o.Summary().falls, 1);
  ASSERT_FALSE(o.Events().empty());
  EXPECT_EQ(o.Events().back().kind, "fall_to_side");
  EXPECT_NEAR(o.Events().back().t_s, 0.500 + 0.020, 1.5e-3);  // after the 20 ms debounce
  run(0.0, 50);
  run(25.0, 10);  // shorter than the debounce: a transient, not a fall
  EXPECT_EQ(o.Summary().falls, 1);
  EXPECT_FALSE(Find(o.Verdicts(), "no_fall").pass);
}

}  // namespace
}  // namespace halemu::emu
