// The engine's private state (not installed), split as pinocchio splits Model and Data:
//   Deployment  what deploy() fixes: entities and their kinematic models, joint names and
//               limits, task and generator definitions, the solver problem's layout, the driver
//               type and its checked configuration. Built once, then held const.
//   Data        what the cycles change: q, qdot, every task's outputs, setpoints, rows and
//               errors, the problem's values, the solver's workspace, time, events, statecharts.
//               Preallocated at deploy; the cycle after start() allocates nothing.
// The per-cycle functions are free functions taking (const Deployment&, Data&) (cycle.cpp).
//
// Files the engine is split into:
//   engine.cpp            the Engine's public calls: start/update, run-time changes, introspection
//   cycle.cpp             per-cycle arithmetic and events: kinematics, task rows, monitors, limits
//   deploy.cpp            deploy(): the deployment steps as named functions, then the Data
//   chart_api.cpp         the statecharts' itasc.* functions, one table; loading the charts
//   inline_properties.cpp inline config tables as property sources
//   task_math.hpp         the engine's smallest pieces of arithmetic, testable on their own
#pragma once

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <deque>

#include "fault.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/dsl/loader.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/runtime/task_math.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"
#include "saturation.hpp"
#include "stall.hpp"

namespace itasc::runtime {

namespace kin = itasc::kinematics;

// The application lifecycle's end states (paper fig. 3) by the names the statechart library's
// lifecycle gives them.
inline constexpr std::string_view kLifecycleStopped = "stopped";
inline constexpr std::string_view kLifecycleEmergency = "emergency";
// Default acceleration limit per unit velocity limit (1/s): full speed in 0.1 s.
inline constexpr double kDefaultAccelerationPerVelocity = 10.0;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat6F = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kin::kMaxVkcDof>;
using MatF6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kin::kMaxVkcDof, 6>;

// ---------------------------------------------------------------------------------------------
// What deploy() fixes.

struct Deployment {
  struct FrameAt {
    int entity = -1;
    int frame = -1;
  };
  struct Entity {
    std::string name;
    bool robot = true;
    kin::KinematicModel model;
    int offset = 0;     // robots: into q; objects: into the object joints
    int root_link = 0;  // the link the scene places (0: the URDF root)
    std::string urdf;   // resolved path
    Eigen::Isometry3d location = Eigen::Isometry3d::Identity();      // world <- root_link
    Eigen::Isometry3d world_T_root = Eigen::Isometry3d::Identity();  // world <- URDF root
    Eigen::VectorXd initial;  // the configuration deployed (URDF, then initial_configuration)
    bool carried = false;     // (comanip) objects: a grasp carries it rigidly (`carried`)
  };
  struct Task {
    std::string name, path;
    const ComponentType* cc_type = nullptr;
    bool feature = true;
    bool sparse = false;  // rows switch on and off one by one (per-row blocks)
    FrameAt o1, o2;
    int robot = -1;  // entity index of a joint-space task's robot
    std::optional<kin::Vkc> vkc;
    double svd_threshold = 1e-6;
    int generator = -1;
    int wrench = -1;  // (comanip) index into context.wrench_frames: its CC takes o2's wrench
    int m = 0;                // outputs
    std::vector<int> blocks;  // its first solver block in each level
    ConvergenceTolerance tolerance;
    int converged_event = -1;
    int stalled_event = -1;  // e_<task>_stalled
    // The TaskSetting as deployed; statecharts change the live values (Data::Task).
    bool enabled = true;
    double weight = 1.0;
    int priority = 1;
    double transition_time = 0.0;  // a run-time change blends in over this time (s)
    int level = 0;
  };
  struct Generator {
    std::string name;
    int task = -1;
    int finished_event = -1;
  };
  // (ros, added) A SceneElement located by the driver (`location = External{...}`),
  // context.external_frames order: the measured world <- root_link pose becomes the entity's
  // world_T_root = pose * root_T_link^-1.
  struct ExternalAt {
    int entity = -1;
    Eigen::Isometry3d link_T_root = Eigen::Isometry3d::Identity();
    bool has_initial = false;
  };
  // The object joint a grasp pair moves (context.grasp_pairs order); qi = -1: the whole
  // object, carried rigidly by the gripper (an object with `carried` set).
  struct HeldJoint {
    int entity = -1, qi = -1;  // the object entity and its joint
  };

  const model::Model* model = nullptr;
  double period = 0.001;
  std::vector<Entity> entities;
  int n = 0;  // robot joints, stacked
  std::vector<std::string> joint_names, object_joint_names;
  std::vector<double> lower, upper, vmax;  // vmax: scaled velocity limits
  // Acceleration limits: the commanded qdot changes by at most amax * period per cycle.
  std::vector<double> amax;
  // Joint weights as a change of variables z = Lq qdot, Lq = diag(sqrt(w)): the solver sees
  // A Lq^-1 with unit weights, so the hierarchy stays exact whatever the weights (the WDLS
  // formula with weights inside lets lower levels leak into higher ones).
  Eigen::VectorXd joint_scale;  // 1/sqrt(w)
  std::vector<double> object_lower, object_upper, object_initial;
  std::vector<Task> tasks;
  std::vector<Generator> generators;
  std::vector<int> priorities;  // level -> priority number
  std::unique_ptr<solver::ProblemLayout> layout;
  solver::JointLimits limits;
  bool uses_bounds = false;  // the solver type takes joint bounds
  // The robot boundary: what a driver is given, the frames it sees, the objects' joints.
  DriverContext context;
  const ComponentType* driver_type = nullptr;  // of the model's (first) Driver entity
  Config driver_config;
  std::vector<FrameAt> frame_refs;     // context.frames
  std::vector<HeldJoint> held_joints;  // context.grasp_pairs
  std::vector<ExternalAt> externals;   // context.external_frames
  // The names of the events the engine and the driver raise, interned at deploy (ids above);
  // Data::event_names starts with them.
  std::vector<std::string> event_names;
  std::size_t event_queue_capacity = 64;  // events one cycle may raise
  int emergency_event = -1;               // e_emergency, raised when a fault latches (fault.cpp)
  int stalled_event = -1;                 // e_stalled (stall.cpp)
  double stall_time = 0.0;                // s, DeployOptions::stall_time (0: off)

  int find_task(std::string_view name) const noexcept;
  int find_generator(std::string_view name) const noexcept;
  std::vector<std::string> task_names() const;
  std::vector<std::string> generator_names() const;
  std::string level_list() const;  // "1, 2, 3"
};

// "unknown task 'x'; did you mean 'y'?"
std::string unknown(std::string_view what, std::string_view name,
                    const std::vector<std::string>& known);

// ---------------------------------------------------------------------------------------------
// What the cycles change. The component instances (constraint controllers, setpoint
// generators, the solver) and the statecharts hold state of their own, so they live here.

struct Data {
  struct Entity {
    std::unique_ptr<kin::Data> kin;  // poses at the last evaluation
    Eigen::VectorXd q;               // scratch: this entity's joints
    Mat6X J;                         // 6 x model.nq() scratch
  };
  struct Task {
    bool enabled = true;
    double weight = 1.0;
    int priority = 1;
    int level = 0;
    std::unique_ptr<ConstraintController> cc;
    std::vector<double> y, y_d, ydot_ff, ydot_d, error, w, ydot;
    std::vector<double> force;  // J_f^T w on o2 (tasks whose CC takes a wrench; else empty)
    Eigen::VectorXd chi;  // m entries (feature tasks)
    Mat6X J1, J2, Jq;     // 6 x n (feature tasks)
    Mat6F Jf;
    MatF6 H;
    Eigen::MatrixXd A;  // m x n
    double pos_err = 0, rot_err = 0, dist = 0, angle = 0;
    bool converged = false;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  };
  struct Generator {
    std::unique_ptr<SetpointGenerator> g;
    bool started = false;
    bool was_finished = false;
  };
  // The engine's estimate of an object joint the driver does not measure while a grasp pair
  // holds it: it follows the tool frame along the joint's axis, or about it for a revolute
  // joint (a door), with the axis and pivot as they were at the grasp (context.grasp_pairs order).
  struct Hold {
    bool active = false;
    bool revolute = false;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    double q0 = 0.0;
    // (comanip) A carried object: its URDF root in the tool frame, fixed at the grasp.
    Eigen::Isometry3d tool_T_root = Eigen::Isometry3d::Identity();
  };
  struct ChartSlot {
    std::string name;
    std::unique_ptr<fsm::Chart> chart;
    std::string_view last_leaf;  // a node's name in the chart's model
    // "file:line" of each transition, made at deploy so that a log record can view it.
    std::vector<std::string> transition_where;
    fsm::TransitionId last_transition = -1;  // the one taken last (it entered the next leaf)
  };
  struct Observer final : fsm::ChartObserver {
    Data* data = nullptr;
    void on_transition(const fsm::Chart& chart, fsm::TransitionId t) override;
    void on_enter(const fsm::Chart& chart, fsm::NodeId state) override;
  };
  struct Pending {
    int event = -1;
    bool from_driver = false;  // not sent back to the driver
  };

  // Sized for `dep` (sizes and initial values); the component instances are set by deploy().
  Data(const Deployment& dep, std::size_t event_log_capacity, std::size_t transition_log_capacity);
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;

  const Deployment* deployment = nullptr;  // the one this Data was sized for (belongs_to())
  double time = 0.0;
  std::vector<double> q, qdot;
  // The last command (after start, the measured velocity): the acceleration limits' origin.
  Eigen::VectorXd qdot_prev;
  Eigen::VectorXd qdot_cmd;
  std::vector<Entity> entities;
  std::vector<Task> tasks;
  std::vector<Generator> generators;
  std::vector<Eigen::Isometry3d> frame_poses;  // Deployment::frame_refs' world poses
  std::vector<double> object_q;                // measured, or the engine's estimate
  std::vector<Wrench> wrenches;                // context.wrench_frames: this period's (0: none)
  std::vector<Hold> holds;
  std::vector<std::uint8_t> external_seen;   // per Deployment::externals: a pose was applied
  std::unique_ptr<solver::Problem> problem;  // the values of Deployment::layout
  std::unique_ptr<solver::Solver> solver;    // with its workspace
  Driver* driver = nullptr;
  EventSink sink;  // the driver's events into the queue
  bool started = false;

  // Interned event names: a deque, so that log records may view them while names are added.
  // Not in the Deployment: a caller may raise a name no part of the model mentions.
  std::deque<std::string> event_names;
  std::vector<double> call_numbers;  // scratch of the statechart API (reserved)
  std::vector<Pending> pending;      // events raised this cycle (capacity reserved)
  std::size_t dropped = 0;           // events beyond the queue's capacity (reported, never silent)

  std::unique_ptr<fsm::FsmHost> host;
  fsm::EventBus bus;
  std::vector<ChartSlot> charts;
  Observer observer;
  // The application chart and its lifecycle's end states (paper fig. 3), resolved once at
  // deploy; here because they index the charts.
  int app_chart = -1;
  fsm::NodeId stopped_state = fsm::kNoNode, emergency_state = fsm::kNoNode;
  RingLog<TransitionRecord> transitions;
  RingLog<EventRecord> events;
  std::function<void(const TransitionRecord&)> on_transition;
  Diagnostics runtime_diags;
  bool in_step = false;
  // The first fault of the run (fault.cpp): from its cycle on the command is zero.
  FaultLatch fault;
  // Stall detection (stall.cpp): what limited this cycle's command, each task's progress.
  StallWatch stall;
  // The command's box and the re-solve with saturated joints fixed (saturation.cpp).
  Saturation saturation;

  int intern(std::string_view e);
  void queue(int ev, bool from_driver = false) noexcept {
    if (ev < 0) return;
    if (pending.size() < pending.capacity()) {
      pending.push_back({ev, from_driver});
    } else {
      ++dropped;
    }
  }
  void log_event(int ev) noexcept { events.push({time, event_names[ev]}); }
  DriverView view() const noexcept {
    DriverView v;
    v.frames = frame_poses;
    v.q = q;
    v.object_q = object_q;
    v.time = time;
    return v;
  }
  // An event for the connected driver (statechart actions, the engine's own events).
  void to_driver(int ev) {
    if (driver) driver->on_event(event_names[ev], view(), sink);
  }
  // Events of this cycle: the driver, then every chart, until all are idle.
  void process_events();
  // The charts' diagnostics of their last steps into runtime_diags; the first error (an action
  // that failed or hit the sandbox's limits) latches a fault of its chart.
  void collect_chart_diagnostics() noexcept;
  // The safe state: zero velocity from now on, e_emergency queued for the statecharts.
  void on_fault() noexcept;

  // The application-level statechart reached a state it cannot leave.
  bool finished() const noexcept;
  bool in_emergency() const noexcept;
  // The application chart's lifecycle end states: the root's children named by the lifecycle
  // (kLifecycleStopped, kLifecycleEmergency), as node ids compared each cycle.
  void resolve_lifecycle() noexcept;
  Status outcome() const noexcept;  // Working, Finished or Emergency
};

// "This Data belongs to this Deployment": made for it and still of its sizes. Always on (a
// handful of comparisons per cycle); a failure is an InternalError, never undefined behaviour.
[[nodiscard]] Status belongs_to(const Deployment& dep, const Data& data) noexcept;

// ---------------------------------------------------------------------------------------------
// Per-cycle functions (cycle.cpp).

// Forward kinematics of the scene at data.q; the objects at their measured positions where the
// driver measures them (m != nullptr), else at the engine's estimate (a held object follows the
// tool).
[[nodiscard]] Status evaluate_kinematics(const Deployment& dep, Data& data,
                                         const Measured* m) noexcept;
// Task ti's outputs: chi_f by inverse position kinematics (the previous value is the hint), or
// the robot's joints. Also for disabled tasks, so that chi_f stays continuous and a generator
// started later starts from where the task really is.
[[nodiscard]] Status measure_task(const Deployment& dep, Data& data, std::size_t ti) noexcept;
// Setpoints, the CC, and the task's rows in the solver problem (after measure_task()).
[[nodiscard]] Status task_rows(const Deployment& dep, Data& data, std::size_t ti) noexcept;
// Measure every task and (all, or the enabled ones) make their rows; the failing task's index.
[[nodiscard]] Status evaluate_tasks(const Deployment& dep, Data& data, bool enabled_only) noexcept;
// Switches the blocks of task ti in `level` on or off.
void activate(const Deployment& dep, Data& data, std::size_t ti, int level, bool on) noexcept;
// The solver's joint bounds for this cycle: position and velocity bounds, and the acceleration
// limits around the last command (uses_bounds solvers only).
[[nodiscard]] Status set_bounds(const Deployment& dep, Data& data) noexcept;
// The solver's answer within each joint's velocity, position and acceleration limits
// (data.qdot_cmd, in place; saturation.cpp): the joints outside fixed at their bounds, the
// problem solved again for the others.
[[nodiscard]] Status limit_command(const Deployment& dep, Data& data) noexcept;
// A run-time change of the tasks blended into the solver's answer (saturation.cpp), before
// limit_command().
void blend_command(const Deployment& dep, Data& data) noexcept;
// A change of task ti's setting: blended in over its transition_time from the next cycle on.
inline void note_change(const Deployment& dep, Data& data, std::size_t ti) noexcept {
  data.saturation.blend_pending =
      std::max(data.saturation.blend_pending, dep.tasks[ti].transition_time);
}
// Advances the started generators by one period; their e_<name>_finished events.
[[nodiscard]] Status step_generators(const Deployment& dep, Data& data) noexcept;
// e_<task>_converged when task ti converges.
void monitor(const Deployment& dep, Data& data, std::size_t ti) noexcept;
[[nodiscard]] Status start_generator_at(const Deployment& dep, Data& data, std::size_t gi) noexcept;

// Faults (fault.cpp): each latches the fault it describes (the first of the run only), naming
// its source, and returns the latched fault's status.
[[nodiscard]] Status measured_fault(const Deployment& dep, Data& data, const Measured& m,
                                    const Status& cause) noexcept;
[[nodiscard]] Status controller_fault(const Deployment& dep, Data& data, std::size_t ti,
                                      const Status& cause) noexcept;
// NaN or inf in what task ti's controller computed (ydot_d, error, weights).
[[nodiscard]] Status check_controller(const Deployment& dep, Data& data, std::size_t ti) noexcept;
[[nodiscard]] Status generator_fault(const Deployment& dep, Data& data, std::size_t gi,
                                     const Status& cause) noexcept;
// NaN or inf in generator gi's setpoint (position, velocity).
[[nodiscard]] Status check_generator(const Deployment& dep, Data& data, std::size_t gi) noexcept;
[[nodiscard]] Status solver_fault(const Deployment& dep, Data& data,
                                  const solver::Status& s) noexcept;
// Any other failure of the cycle (of task `task` when one is named).
[[nodiscard]] Status engine_fault(const Deployment& dep, Data& data, const Status& cause,
                                  std::string_view task = {}) noexcept;

// Stall detection (stall.cpp): this cycle's limiting joint (after limit_command), then each
// task's progress (after the monitors).
void find_limit(const Deployment& dep, Data& data, int velocity_joint,
                int acceleration_joint) noexcept;
void watch_progress(const Deployment& dep, Data& data) noexcept;

// Run-time changes by name (the statecharts' itasc.* functions and Engine's calls).
[[nodiscard]] Outcome set_task_enabled(const Deployment& dep, Data& data, std::string_view task,
                                       bool on);
[[nodiscard]] Outcome set_task_weight(const Deployment& dep, Data& data, std::string_view task,
                                      double w);
[[nodiscard]] Outcome set_task_priority(const Deployment& dep, Data& data, std::string_view task,
                                        int p);
[[nodiscard]] Outcome start_generator(const Deployment& dep, Data& data, std::string_view g);
[[nodiscard]] Outcome stop_generator(const Deployment& dep, Data& data, std::string_view g);
[[nodiscard]] Outcome set_generator_goal(const Deployment& dep, Data& data, std::string_view g,
                                         std::span<const double> v);

// ---------------------------------------------------------------------------------------------

struct Engine::Impl {
  explicit Impl(std::unique_ptr<const Deployment> d, const DeployOptions& options)
      : dep(std::move(d)),
        data(*dep, options.event_log_capacity, options.transition_log_capacity) {}
  const std::unique_ptr<const Deployment> dep;  // never changes after deploy()
  Data data;
};

// chart_api.cpp: the itasc.* functions statecharts call, and the charts of the model.
void install_chart_api(const Deployment& dep, Data& data);
void load_charts(Data& data, const model::Model& m, Diagnostics& diags);

}  // namespace itasc::runtime
