#include "itasc/runtime/driver.hpp"

#include <algorithm>
#include <cmath>

namespace itasc::runtime {

namespace {
constexpr std::size_t kMaxAttachments = 4;
}

SimulationDriver::SimulationDriver(std::vector<double> q0, std::vector<double> lower,
                                   std::vector<double> upper, std::vector<double> velocity_limit)
    : q_(std::move(q0)),
      qdot_(q_.size(), 0.0),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      vmax_(std::move(velocity_limit)) {
  lower_.resize(q_.size(), -INFINITY);
  upper_.resize(q_.size(), INFINITY);
  vmax_.resize(q_.size(), INFINITY);
  attached_.resize(kMaxAttachments);
  q_obj_.reserve(8);
  lower_obj_.reserve(8);
  upper_obj_.reserve(8);
}

Result SimulationDriver::read(std::span<double> q, std::span<double> qdot) noexcept {
  if (q.size() != q_.size() || qdot.size() != q_.size()) {
    return fail(Status::WrongSize, "SimulationDriver: joint vector has the wrong size");
  }
  std::copy(q_.begin(), q_.end(), q.begin());
  std::copy(qdot_.begin(), qdot_.end(), qdot.begin());
  return {};
}

Result SimulationDriver::write(std::span<const double> qdot, double dt) noexcept {
  if (qdot.size() != q_.size()) {
    return fail(Status::WrongSize, "SimulationDriver: command has the wrong size");
  }
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!std::isfinite(qdot[i])) {
      std::fill(qdot_.begin(), qdot_.end(), 0.0);  // hold still rather than integrate garbage
      return fail(Status::NotFinite, "SimulationDriver: joint velocity command not finite",
                  static_cast<int>(i));
    }
  }
  last_clamps_ = 0;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    double v = qdot[i];
    // A command at the limit up to rounding is not a clamp.
    if (std::abs(v) > vmax_[i] * (1.0 + 1e-9)) {
      v = std::clamp(v, -vmax_[i], vmax_[i]);
      ++velocity_clamps_;
      ++last_clamps_;
    }
    double q = q_[i] + v * dt;
    if (q > upper_[i] || q < lower_[i]) {
      q = std::clamp(q, lower_[i], upper_[i]);
      ++position_clamps_;
      ++last_clamps_;
    }
    qdot_[i] = (q - q_[i]) / dt;
    q_[i] = q;
  }
  return {};
}

Result SimulationDriver::set_positions(std::span<const double> q) noexcept {
  if (q.size() != q_.size()) {
    return fail(Status::WrongSize, "SimulationDriver: joint vector has the wrong size");
  }
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!std::isfinite(q[i])) return fail(Status::NotFinite, "SimulationDriver: q not finite");
    q_[i] = std::clamp(q[i], lower_[i], upper_[i]);
    qdot_[i] = 0.0;
  }
  return {};
}

int SimulationDriver::add_object_joint(double q0, double lower, double upper) {
  q_obj_.push_back(std::clamp(q0, lower, upper));
  lower_obj_.push_back(lower);
  upper_obj_.push_back(upper);
  return static_cast<int>(q_obj_.size()) - 1;
}

void SimulationDriver::set_object_position(int j, double v) noexcept {
  if (j < 0 || static_cast<std::size_t>(j) >= q_obj_.size()) return;
  q_obj_[j] = std::clamp(v, lower_obj_[j], upper_obj_[j]);
}

Result SimulationDriver::attach(int j, const Eigen::Vector3d& axis,
                                const Eigen::Vector3d& grasp_point) noexcept {
  if (j < 0 || static_cast<std::size_t>(j) >= q_obj_.size()) {
    return fail(Status::NotConfigured, "SimulationDriver: no such object joint", j);
  }
  if (n_attached_ == attached_.size()) {
    return fail(Status::NotConfigured, "SimulationDriver: too many grasps at once", j);
  }
  const double norm = axis.norm();
  if (!(norm > 0.0) || !grasp_point.allFinite()) {
    return fail(Status::NotFinite, "SimulationDriver: grasp axis or point not valid", j);
  }
  attached_[n_attached_++] = {j, axis / norm, grasp_point, q_obj_[j]};
  return {};
}

Result SimulationDriver::follow(const Eigen::Vector3d& grasp_point) noexcept {
  if (!grasp_point.allFinite()) {
    return fail(Status::NotFinite, "SimulationDriver: grasp point not finite");
  }
  for (std::size_t k = 0; k < n_attached_; ++k) {
    const Attachment& a = attached_[k];
    const double travel = a.axis.dot(grasp_point - a.p0);
    q_obj_[a.joint] = std::clamp(a.q0 + travel, lower_obj_[a.joint], upper_obj_[a.joint]);
  }
  return {};
}

}  // namespace itasc::runtime
