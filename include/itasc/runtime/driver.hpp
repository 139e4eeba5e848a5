// The built-in driver, itasc::SimulationDriver: a kinematic simulation of the scene behind the
// io.hpp Driver interface, as the MuJoCo and ROS drivers are. It integrates the commanded joint
// velocities within the URDF limits and simulates a gripper: e_grasp closes it on the nearest
// graspable pair of DriverContext::grasp_pairs within `grasp_distance` (e_grasped, else
// e_grasp_failed), and every other gripper on its own nearest pair within that distance (two hands
// on one tray); e_release opens them (e_released). It does not measure the objects: a
// kinematic simulation has no drawer physics, so a held drawer moves as the engine's estimate
// moves it (it follows the gripper, see Measured::grasped).
// (comanip) It also plays a scripted person: a wrench profile on one of the frames whose wrench
// the engine takes (DriverContext::wrench_frames), pushes that start and end smoothly.
#pragma once

#include <cstddef>
#include <cstdint>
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
    // (comanip) The scripted person: pushes on DriverContext::wrench_frames[wrench_frame] (-1:
    // none). wrench_profile holds segments of 8 numbers: start and end time (s, from the start
    // of the run, or from wrench_start_event), then the wrench (fx fy fz in N, mx my mz in N m,
    // world coordinates). Each push rises from 0 over wrench_ramp s (a half cosine) and falls
    // back over the same time before its end; overlapping pushes add up.
    int wrench_frame = -1;
    std::vector<double> wrench_profile = {};
    double wrench_ramp = 0.2;
    std::string wrench_start_event = {};  // "": the profile's clock starts with the run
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
  // The grasp pair held (index into DriverContext::grasp_pairs), -1 when the gripper is open;
  // with two grippers closed, the one e_grasp closed first (the nearest pair).
  int held() const noexcept { return held_; }
  // (comanip) Whether grasp pair i is held (each gripper holds at most one).
  bool holding(std::size_t i) const noexcept { return i < holding_.size() && holding_[i] != 0; }
  std::size_t position_clamps() const noexcept { return position_clamps_; }
  std::size_t velocity_clamps() const noexcept { return velocity_clamps_; }
  // (comanip) The scripted wrench `t` s into the profile (zero outside every push).
  Wrench scripted_wrench(double t) const noexcept;
  // Seconds since the profile's clock started (negative: not yet started).
  double profile_time() const noexcept { return profile_started_ ? clock_ - profile_t0_ : -1.0; }
  // Why the last e_grasp failed ("" when it did not).
  const std::string& grasp_failure() const noexcept { return grasp_failure_; }

 private:
  const DriverContext* context_;
  Options options_;
  double dt_ = 0.001;
  std::vector<double> q_, qdot_, lower_, upper_, vmax_;
  int held_ = -1;
  std::vector<std::uint8_t> holding_;  // per grasp pair: closed on it (one pair per gripper)
  double clock_ = 0.0;                 // s since open()
  double profile_t0_ = 0.0;
  bool profile_started_ = false;
  std::size_t position_clamps_ = 0, velocity_clamps_ = 0;
  std::string grasp_failure_;
};

}  // namespace itasc::runtime
