// The built-in driver, itasc::SimulationDriver: a kinematic simulation of the scene behind the
// io.hpp Driver interface, as the MuJoCo and ROS drivers are. It integrates the commanded joint
// velocities within the URDF limits and simulates a gripper: e_grasp closes it on the nearest
// graspable pair of DriverContext::grasp_pairs within `grasp_distance` (e_grasped, else
// e_grasp_failed), e_release opens it (e_released). It does not measure the objects: a
// kinematic simulation has no drawer physics, so a held drawer moves as the engine's estimate
// moves it (it follows the gripper, see Measured::grasped).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "itasc/runtime/io.hpp"

namespace itasc::runtime {

class Config;

class SimulationDriver final : public Driver {
 public:
  static constexpr std::string_view kType = "itasc::SimulationDriver";

  struct Options {
    double period = 0.0;           // its `period` property (0: none)
    double grasp_distance = 0.01;  // m
    // Initial positions by robot joint index (Engine::joint_names() order): its
    // `initial_positions`, over the model's initial configuration.
    std::vector<std::pair<int, double>> initial_positions;
  };

  SimulationDriver(const DriverContext& context, Options options);
  // The registry's factory: options from the checked properties of a Driver entity.
  static std::unique_ptr<Driver> make(const Config& config, const DriverContext& context);
  // The checks the factory cannot report: joint names and limits of `initial_positions`.
  static void check(const Config& config, const DriverContext& context, Diagnostics& diags);

  bool open(Measured& first, Diagnostics& diags) override;
  Status read(Measured& measured) noexcept override;
  // q += clamp(qdot, +-vmax) dt, then q is clamped to [lower, upper]; every clamp is counted.
  Status write(const Command& command, const DriverView& view) noexcept override;
  void on_event(std::string_view event, const DriverView& view, const EventSink& raise) override;
  void close() noexcept override;
  double period() const noexcept override { return options_.period; }
  std::size_t limit_clamps() const noexcept override { return position_clamps_ + velocity_clamps_; }

  // Tools and tests: puts the robot joints at q (clamped to the limits), at rest.
  Status set_positions(std::span<const double> q) noexcept;
  std::span<const double> positions() const noexcept { return q_; }
  // The grasp pair held (index into DriverContext::grasp_pairs), -1 when the gripper is open.
  int held() const noexcept { return held_; }
  std::size_t position_clamps() const noexcept { return position_clamps_; }
  std::size_t velocity_clamps() const noexcept { return velocity_clamps_; }
  // Why the last e_grasp failed ("" when it did not).
  const std::string& grasp_failure() const noexcept { return grasp_failure_; }

 private:
  const DriverContext* context_;
  Options options_;
  double dt_ = 0.001;
  std::vector<double> q_, qdot_, lower_, upper_, vmax_;
  int held_ = -1;
  std::size_t position_clamps_ = 0, velocity_clamps_ = 0;
  std::string grasp_failure_;
};

}  // namespace itasc::runtime
