// trajectory_generators::CartesianGeneratorPos: a point-to-point motion of o2 relative to o1 on a
// straight line in position and a slerp in orientation (one rotation about a fixed axis), timed
// by one trapezoidal profile of the path parameter so that the speed of o2's origin, its angular
// speed and both accelerations stay within their limits, and position and orientation arrive
// together. Its outputs are the task's feature coordinates: each cycle the pose on the path goes
// through the VKC's inverse kinematics (continuous from the last cycle's coordinates), and the
// pose's twist through the pseudo-inverse of J_f, for the controller's feed-forward.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "itasc/kinematics/vkc.hpp"
#include "itasc/runtime/components.hpp"

namespace itasc::runtime {

struct CartesianLimits {
  double velocity = 0.1;              // m/s, of o2's origin
  double acceleration = 0.1;          // m/s^2
  double angular_velocity = 0.5;      // rad/s
  double angular_acceleration = 0.5;  // rad/s^2
};

class CartesianGeneratorPos final : public SetpointGenerator {
 public:
  // `goal`: the target pose as the task's feature coordinates (vkc.dof() values), or empty (hold
  // until set_goal). vkc.dof() at most solver::kPinvMaxCols.
  CartesianGeneratorPos(kinematics::Vkc vkc, const CartesianLimits& limits,
                        std::vector<double> goal = {});

  std::size_t size() const noexcept override { return pos_.size(); }
  Status start(std::span<const double> current) noexcept override;
  void stop() noexcept override;
  Status set_goal(std::span<const double> goal) noexcept override;
  Status step(double dt) noexcept override;
  std::span<const double> position() const noexcept override { return pos_; }
  std::span<const double> velocity() const noexcept override { return vel_; }
  bool running() const noexcept override { return running_; }
  bool finished() const noexcept override { return finished_; }

  double duration() const noexcept { return duration_; }
  double time() const noexcept { return t_; }
  // The pose (o1 <- o2) on the path at the current time.
  const Eigen::Isometry3d& pose() const noexcept { return pose_; }

 private:
  Status plan() noexcept;  // from pose_ (at rest) to the goal
  Status sample() noexcept;

  kinematics::Vkc vkc_;
  CartesianLimits lim_;
  std::vector<double> goal_;
  bool has_goal_ = false;
  Eigen::VectorXd chi_;                        // the last coordinates (the IK's hint)
  Eigen::Matrix<double, 6, Eigen::Dynamic> jf_;  // J_f at chi_
  Eigen::MatrixXd h_;                          // its pseudo-inverse
  Eigen::Isometry3d from_ = Eigen::Isometry3d::Identity(), to_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d line_ = Eigen::Vector3d::Zero();  // to - from (o1 coordinates)
  Eigen::Vector3d axis_ = Eigen::Vector3d::UnitZ();  // of from^-1 to, in from's coordinates
  double angle_ = 0.0;
  std::vector<double> pos_, vel_;
  bool running_ = false, finished_ = false;
  double t_ = 0.0, duration_ = 0.0, s_acc_ = 0.0, s_vel_ = 0.0, t_acc_ = 0.0;
};

}  // namespace itasc::runtime
