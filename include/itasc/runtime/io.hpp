// The engine's boundary with the robot, and the interface every driver implements.
//
// CONTRACT (session 4, lead): this header is the agreement between the engine (issue 11), the
// MuJoCo driver (issue 13), the ROS driver (issue 12) and generated code (issue 16). The names
// and the meaning of each member are fixed; the engine's owner may add members, but not change
// what is here without telling the driver owners.
//
// The caller owns the loop (ruckig-style):
//
//   auto app = itasc::load("app.lua", {}, diags);            // every check `itasc check` makes
//   auto engine = itasc::runtime::Engine::deploy(*app, {}, diags);
//   itasc::runtime::Measured measured = engine->make_measured();
//   itasc::runtime::Command command = engine->make_command();
//   read_robot(measured);                                    // the caller's own I/O
//   engine->start(measured);
//   while (engine->update(measured, command).code == StatusCode::Working) {
//     send_velocities(command.qdot); wait_period(); read_robot(measured);
//   }
//
// `itasc run` is one such caller: it builds the Driver the model's Driver entity names (from the
// registry, by its `type`) and lets the Driver fill `measured` and take `command`.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/runtime/status.hpp"

namespace itasc::model {
struct Model;
}

namespace itasc::runtime {

class Config;
class Engine;

// (comanip, added) An external wrench on a frame: force (N) then moment (N m) about the frame's
// origin, both in world coordinates, acting on the body the frame belongs to (a person pushing
// the gripper forward is a force along +x of the world when the world's x points forward).
using Wrench = Eigen::Matrix<double, 6, 1>;

// What the robot tells the engine each period. Sized once by Engine::make_measured(); the
// caller (or a driver) overwrites the values in place, never resizes.
struct Measured {
  double time = 0.0;                // s, the caller's clock (informational; the engine steps by its period)
  std::vector<double> q;            // robot joints, stacked in Engine::joint_names() order
  std::vector<double> qdot;         // same order
  // Object joints (a drawer's slide, a door's hinge) in Engine::object_joint_names() order.
  // Where the caller cannot measure one, it leaves object_q_measured[i] = 0 and the engine keeps
  // its own estimate (an object joint moved by a grasping gripper follows the gripper).
  std::vector<double> object_q;
  std::vector<std::uint8_t> object_q_measured;
  // Poses in the world frame of the scene's external inputs (SceneElements located by
  // `External{...}`: world <- the entity's placed link), in DriverContext::external_frames order;
  // the engine uses a pose when its flag is 1 and keeps the last one (or `initial`) otherwise.
  std::vector<Eigen::Isometry3d> external_frames;
  std::vector<std::uint8_t> external_frames_valid;
  // (engine, added) One flag per DriverContext::grasp_pairs entry: 1 while the driver holds that
  // pair's object (the gripper closed on the handle). An object joint it does not measure then
  // follows the tool frame along the joint's axis, from where both were when the flag rose.
  std::vector<std::uint8_t> grasped;
  // (comanip, added) The external wrench on each DriverContext::wrench_frames entry (a force
  // sensor, or the simulation's scripted person), flagged by wrenches_valid. Where the flag is 0
  // the engine takes no wrench (zero) for that frame this period.
  std::vector<Wrench> wrenches;
  std::vector<std::uint8_t> wrenches_valid;
};

// What the engine asks of the robot each period.
struct Command {
  std::vector<double> qdot;  // rad/s or m/s, Engine::joint_names() order
};

// One robot or object of the scene as a driver sees it at setup.
struct SceneJoint {
  std::string name;          // URDF joint name
  double lower = 0.0, upper = 0.0;       // position limits (rad or m; +-inf for continuous)
  double velocity_limit = 0.0;           // from the URDF (before velocity_limit_scale)
  double effort_limit = 0.0;             // from the URDF (0 when not given)
  bool revolute = true;                  // false: prismatic
  double initial = 0.0;                  // (engine, added) the model's initial position (URDF,
                                         // or the entity's initial_configuration)
};
struct SceneEntity {
  std::string name;                 // model name ("pr2", "upper_drawer")
  bool robot = true;                // false: an object (its joints are not commanded)
  std::string urdf;                 // resolved path of its URDF (confined to the model folder or the shipped robots)
  std::string root_link;            // the link the SceneElement places
  Eigen::Isometry3d location = Eigen::Isometry3d::Identity();  // SceneElement, world <- root_link
  std::vector<SceneJoint> joints;   // movable joints, in the engine's q (or object_q) order
  int offset = 0;                   // robots: first index into q; objects: into object_q
};

// A pair the engine considers graspable: a robot frame and an object frame that share a task,
// where the object frame is moved by an object joint. The driver decides what grasping means
// (the simulation attaches, MuJoCo closes a weld, a real gripper closes).
struct GraspPair {
  int tool_frame = -1;      // index into DriverContext::frames
  int object_frame = -1;    // index into DriverContext::frames
  int object_joint = -1;    // index into object_q of the joint nearest the object frame;
                            // (comanip) -1: the object is carried whole (its `carried` property)
};

// Handed to a driver's factory. Valid for the engine's lifetime.
struct DriverContext {
  std::string name;                       // the Driver entity's name
  std::string path;                       // its model path ("app.drivers[1]")
  int robot = -1;                         // (engine, added) index into `entities` of the robot
                                          // the Driver entity drives (-1: none named)
  const model::Model* model = nullptr;
  double period = 0.001;                  // s
  std::vector<SceneEntity> entities;      // every robot and object, in model order
  std::vector<std::string> joint_names;   // = Engine::joint_names()
  std::vector<std::string> object_joint_names;
  // Frames whose world pose the engine hands to write() every period ("pr2.r_gripper_tool_frame"):
  // every task's o1 and o2, every entity's root. Drivers that broadcast TF or grasp use them.
  std::vector<std::string> frames;
  std::vector<GraspPair> grasp_pairs;
  // (ros, added) The SceneElements whose location the driver measures (`location =
  // External{...}` in the model), in Measured::external_frames order: the driver writes each one's
  // world <- root_link pose there and sets its external_frames_valid flag when it has one.
  struct ExternalFrame {
    std::string entity;        // the placed robot or object ("upper_drawer")
    bool tf = true;            // true: a TF frame; false: a geometry_msgs/PoseStamped topic
    std::string source;        // the TF frame or the topic, as the model wrote it
    std::string path;          // "app.itasc.scene[2].location"
    bool has_initial = false;  // the model gave `initial` (else the driver must measure it)
    SourceRegion where;        // where the model wrote it
  };
  std::vector<ExternalFrame> external_frames;
  // (comanip, added) The frames whose external wrench the engine takes (Measured::wrenches
  // order): o2 of every task whose constraint controller yields to a wrench (an impedance or
  // admittance controller), each once, named as in `frames` ("pr2.r_gripper_tool_frame").
  std::vector<std::string> wrench_frames;
};

// The engine's state a driver may use when it writes (poses are world frame, this period).
struct DriverView {
  std::span<const Eigen::Isometry3d> frames;  // DriverContext::frames order
  std::span<const double> q;                  // the engine's joint positions
  std::span<const double> object_q;           // the engine's object joint estimate
  double time = 0.0;
  // (ros, added) The engine itself in Engine::driver_view() (nullptr in on_event): its tasks'
  // errors and the solver's report of this period, for drivers that publish them. Read only
  // what allocates nothing (Engine::task(i), Engine::solver().report()).
  const Engine* engine = nullptr;
};

// Raises an event into the engine (a driver's e_grasped, e_grasp_failed, e_released).
using EventSink = std::function<void(std::string_view event)>;

class Driver {
 public:
  virtual ~Driver() = default;
  // Setup, may allocate: connect, and fill `first` with the first measurement (sized as
  // Engine::make_measured()). Problems go to `diags` with the Driver entity's path.
  virtual bool open(Measured& first, Diagnostics& diags) = 0;
  // Every period: the latest measurement, in place.
  virtual Status read(Measured& measured) noexcept = 0;
  // Every period: send the command. `view` holds the frame poses the driver asked for.
  virtual Status write(const Command& command, const DriverView& view) noexcept = 0;
  // Events the statecharts raise reach the driver (e_grasp, e_release, and any other); it may
  // answer through `raise` (e_grasped / e_grasp_failed / e_released). Not on the cycle's
  // allocation-free path: called while events are processed.
  virtual void on_event(std::string_view event, const DriverView& view, const EventSink& raise) {
    (void)event, (void)view, (void)raise;
  }
  // Stop the robot (zero velocity) and disconnect. Called once, also after a failure.
  virtual void close() noexcept {}
  // The period the driver runs at (its `period` property), 0 when it has none.
  virtual double period() const noexcept { return 0.0; }
  // (engine, added) Times the driver had to clamp a command or a position at a joint limit
  // since open(), for logs (a controller that respects the limits never triggers one); 0 for
  // drivers that do not clamp.
  virtual std::size_t limit_clamps() const noexcept { return 0; }
  // (ros, added) Events the driver received from outside since the last period (the ROS
  // driver's events topic), handed to `raise`; the engine raises them in the statecharts. Called
  // once per period by Engine::update; a driver with nothing to hand over must not allocate.
  virtual void poll_events(const EventSink& raise) { (void)raise; }
  // (ros, added) Each statechart transition as it happens ("itasc", "root.running.reaching",
  // "root.running.grasping"; `from` is "" when the chart enters), for drivers that publish them.
  // Not on the allocation-free path: called while events are processed.
  virtual void on_transition(std::string_view chart, std::string_view from, std::string_view to) {
    (void)chart, (void)from, (void)to;
  }
};

// A driver type's factory, as the registry holds it (kind Driver).
using DriverFactory =
    std::function<std::unique_ptr<Driver>(const Config& config, const DriverContext& context)>;

}  // namespace itasc::runtime
