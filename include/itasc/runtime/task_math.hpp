// The engine's per-cycle arithmetic as free functions, testable without a deployment or a
// statechart: what each cycle does with a task's numbers, one job per function.
#pragma once

#include <Eigen/Core>
#include <algorithm>

namespace itasc::runtime {

// The position of an object joint held by a gripper (prismatic, moving its child along the world
// unit vector `axis` per metre of joint travel): where it was when grasped (q0) plus the travel
// of the grasp point along the axis since then (p - p0), within [lower, upper]. Motion across
// the axis is not transmitted.
inline double follow_grasp(double q0, const Eigen::Vector3d& axis, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& p, double lower, double upper) noexcept {
  return std::clamp(q0 + axis.dot(p - p0), lower, upper);
}

}  // namespace itasc::runtime
