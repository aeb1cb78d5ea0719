// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <vector>

/// The 2-D support polygon of the 3-D oracle (issue 18): the convex hull of the floor points
/// that carry him (the loaded feet's pads) and whether his CoM's ground projection lies in it.
namespace halemu::emu {

/// Convex hull of points in the floor plane (x forward, y left), counter-clockwise, without
/// collinear or repeated points (Andrew's monotone chain). Fewer than 3 distinct points: the
/// distinct ones (a segment, a point, or none).
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

/// Distance of p outside a convex hull from ConvexHull (m): > 0 outside, <= 0 inside (minus
/// the distance to the nearest edge), +infinity for an empty hull. A segment or a point is a
/// polygon of no area: its distance is the distance to it (never negative).
double DistanceOutside(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

}  // namespace halemu::emu
