// itasc::RosDriver: runs an itasc application on a robot that speaks ROS 1.
//
// In: sensor_msgs/JointState (any joint order, split over any number of messages; names map by
// name). Out: joint velocities in one of three forms (one std_msgs/Float64 per joint on
// /<joint>_velocity_controller/command, the PR2's convention; one std_msgs/Float64MultiArray for
// ros_control's JointGroupVelocityController; or one sensor_msgs/JointState with velocities),
// geometry_msgs/Twist for a planar base, tf2_msgs/TFMessage on /tf for every frame the engine
// hands the driver, std_msgs/String events both ways.
//
// The loop is clocked by the robot: read() returns when every joint has a sample newer than
// the previous read, so a command goes out right after the measurement it was computed from.
// When no complete measurement has arrived one period after the last, zero velocities go out
// (the robot stops rather than run on an old command); after `timeout_periods` periods of
// silence of any joint, a NaN, or a stamp older than that, read() fails with DriverFailed
// naming the joint, and from then on only zeros go out.
//
// The control thread (read/write) allocates nothing: roscpp serialises and sends on the
// driver's own publishing thread, and receives on its own spinner thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/drivers/ros_options.hpp"
#include "itasc/runtime/io.hpp"

namespace itasc::runtime {
struct PropertySpec;
struct ComponentType;
class Config;
}  // namespace itasc::runtime

namespace itasc::drivers {

class RosDriver final : public runtime::Driver {
 public:
  RosDriver(RosDriverOptions options, const runtime::DriverContext& context);
  ~RosDriver() override;
  RosDriver(const RosDriver&) = delete;
  RosDriver& operator=(const RosDriver&) = delete;

  bool open(runtime::Measured& first, Diagnostics& diags) override;
  runtime::Status read(runtime::Measured& measured) noexcept override;
  runtime::Status write(const runtime::Command& command,
                        const runtime::DriverView& view) noexcept override;
  void on_event(std::string_view event, const runtime::DriverView& view,
                const runtime::EventSink& raise) override;
  void close() noexcept override;
  double period() const noexcept override;

  // Events that arrived on events_in_topic since the last call, oldest first, handed to
  // `raise` (the engine raises them in the statecharts). Allocates only when there are some.
  void poll_events(const runtime::EventSink& raise) override;
  // Publishes the transition on transitions_topic and every chart's active state on
  // state_topic (latched).
  void on_transition(std::string_view chart, std::string_view from, std::string_view to) override;
  // Publishes a text on the events-out topic (transitions and states as the engine reports
  // them: "transition application: root.a -> root.b").
  void publish_text(std::string_view text);

  const RosDriverOptions& options() const noexcept;
  // Per command written: receipt of the JointState that completed its measurement to the
  // return of its publish (s), the last 65536; the latency benchmark reads them.
  std::vector<double> latencies() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The properties of the registry's itasc::RosDriver entry (beside the common type, robot and
// period), the factory that reads them, the checks `itasc check` makes against the scene, and
// the registry entry itself (src/cli/ros_types.cpp registers it with RegisterBuiltin).
std::vector<runtime::PropertySpec> ros_driver_properties();
RosDriverOptions ros_driver_options(const runtime::Config& config);
void check_ros_driver(const runtime::Config& config, const runtime::DriverContext& context,
                      Diagnostics& diags);
runtime::ComponentType ros_driver_type();
// The joints as the robot's messages name them (the URDF's names), in the engine's order.
std::vector<std::string> ros_joint_names(const runtime::DriverContext& context);
std::unique_ptr<runtime::Driver> make_ros_driver(const runtime::Config& config,
                                                 const runtime::DriverContext& context);

}  // namespace itasc::drivers
