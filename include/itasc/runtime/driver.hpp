// Drivers connect the engine to a robot: read the joint state, write joint velocities. The
// built-in SimulationDriver integrates the commands and simulates the scene's articulated
// objects (a grasped drawer follows the gripper along its axis). Other drivers (MuJoCo, ROS)
// implement the same interface; nothing here assumes the simulation.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "itasc/runtime/status.hpp"

namespace itasc::runtime {

class Driver {
 public:
  virtual ~Driver() = default;
  virtual std::size_t dof() const noexcept = 0;
  virtual Result read(std::span<double> q, std::span<double> qdot) noexcept = 0;
  virtual Result write(std::span<const double> qdot, double dt) noexcept = 0;
};

// itasc::SimulationDriver: q += clamp(qdot, +-vmax) dt, then q is clamped to [lower, upper].
// Every clamp is counted (a controller that respects the limits never triggers one).
class SimulationDriver final : public Driver {
 public:
  SimulationDriver(std::vector<double> q0, std::vector<double> lower, std::vector<double> upper,
                   std::vector<double> velocity_limit);

  std::size_t dof() const noexcept override { return q_.size(); }
  Result read(std::span<double> q, std::span<double> qdot) noexcept override;
  Result write(std::span<const double> qdot, double dt) noexcept override;

  // Puts the robot joints at q (clamped to the limits), at rest. Tools and tests.
  Result set_positions(std::span<const double> q) noexcept;

  // Uncontrolled joints of the scene's objects (the drawer), with their limits. Setup only.
  int add_object_joint(double q0, double lower, double upper);
  std::span<const double> object_positions() const noexcept { return q_obj_; }
  void set_object_position(int j, double v) noexcept;

  // While attached, object joint `j` (prismatic, moving its child along the world unit vector
  // `axis` per metre of joint travel) follows the projection on `axis` of the grasp point's
  // motion since the grasp; motion across the axis is not transmitted.
  Result attach(int j, const Eigen::Vector3d& axis, const Eigen::Vector3d& grasp_point) noexcept;
  void release() noexcept { n_attached_ = 0; }
  bool attached() const noexcept { return n_attached_ > 0; }
  // Updates the attached object joints from the current grasp point (world).
  Result follow(const Eigen::Vector3d& grasp_point) noexcept;

  std::size_t position_clamps() const noexcept { return position_clamps_; }
  std::size_t velocity_clamps() const noexcept { return velocity_clamps_; }
  // Clamps in the last write, for logs and events.
  int last_clamps() const noexcept { return last_clamps_; }

 private:
  struct Attachment {
    int joint = -1;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    double q0 = 0.0;
  };
  std::vector<double> q_, qdot_, lower_, upper_, vmax_;
  std::vector<double> q_obj_, lower_obj_, upper_obj_;
  std::vector<Attachment> attached_;  // capacity fixed at construction
  std::size_t n_attached_ = 0;
  std::size_t position_clamps_ = 0, velocity_clamps_ = 0;
  int last_clamps_ = 0;
};

}  // namespace itasc::runtime
