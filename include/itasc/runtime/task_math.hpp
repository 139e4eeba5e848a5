// The engine's per-cycle arithmetic as free functions, testable without a deployment or a
// statechart: what each cycle does with a task's numbers, one job per function.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace itasc::runtime {

// The position of an object joint held by a gripper (prismatic, moving its child along the world
// unit vector `axis` per metre of joint travel): where it was when grasped (q0) plus the travel
// of the grasp point along the axis since then (p - p0), within [lower, upper]. Motion across
// the axis is not transmitted.
inline double follow_grasp(double q0, const Eigen::Vector3d& axis, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& p, double lower, double upper) noexcept {
  return std::clamp(q0 + axis.dot(p - p0), lower, upper);
}

// The same for a revolute (or continuous) object joint turning its child about the world unit
// vector `axis` through `pivot`: q0 plus the angle the grasp point turned about the axis since
// the grasp (p0 -> p, both projected onto the plane normal to the axis; right-handed about it),
// within [lower, upper]. Motion along the axis and towards or away from it is not transmitted; a
// grasp point on the axis turns nothing.
inline double follow_grasp_revolute(double q0, const Eigen::Vector3d& axis,
                                    const Eigen::Vector3d& pivot, const Eigen::Vector3d& p0,
                                    const Eigen::Vector3d& p, double lower, double upper) noexcept {
  const Eigen::Vector3d a = (p0 - pivot) - axis * axis.dot(p0 - pivot);
  const Eigen::Vector3d b = (p - pivot) - axis * axis.dot(p - pivot);
  const double turned = std::atan2(axis.dot(a.cross(b)), a.dot(b));
  return std::clamp(q0 + turned, lower, upper);
}

}  // namespace itasc::runtime
