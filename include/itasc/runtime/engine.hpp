// The execution engine (M1 -> M0): deploys a verified, compiled model (every entity from the
// component registry, parameters from .cpf files and inline config tables, TaskSettings applied)
// and runs the control cycle the caller's loop drives (ruckig-style, see io.hpp):
//   measured -> kinematics -> each VKC's chi_f and J_f -> each CC's ydot_d and rows
//   (A = C_q - C_f H J_q) -> solver -> command; setpoint generators advance; the statecharts
//   step on the events raised, which also reach the connected Driver.
// After start() the cycle allocates nothing and runs no Lua unless events are to be processed.
//
//   Diagnostics diags;
//   auto engine = runtime::Engine::deploy(model, {}, diags);   // nullptr: see diags
//   auto driver = runtime::make_driver(*engine, diags);        // the model's Driver
//   runtime::Measured measured = engine->make_measured();
//   runtime::Command command = engine->make_command();
//   driver->open(measured, diags);
//   engine->connect(driver.get());
//   runtime::Status s = engine->start(measured);
//   while (s.code == runtime::StatusCode::Working) {
//     if (!driver->read(measured).ok()) break;
//     s = engine->update(measured, command);  // a fault: the zero command, sent all the same
//     if (!driver->write(command, engine->driver_view()).ok() || s.failed()) break;
//   }
//   driver->close();
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/io.hpp"
#include "itasc/runtime/registry.hpp"
#include "itasc/runtime/status.hpp"

namespace itasc::runtime {

// The default of DeployOptions::stall_time (s): well above the time a limited joint takes to
// leave its limit in a task that progresses, well below the time a user waits for a frozen run.
inline constexpr double kDefaultStallTime = 2.0;

// What limited the command while a task stalled.
enum class StallLimit : std::uint8_t {
  None,
  PositionLimit,        // a joint at its position limit (or the solver's margin) pushed outwards
  VelocityScaled,       // a joint saturated at its velocity limit (the name is historical)
  AccelerationLimited,  // a joint at its acceleration limit
};
// "at its position limit", "at its velocity limit", ...
std::string_view stall_limit_name(StallLimit l) noexcept;

// A task that made no progress (DeployOptions::stall_time) while the command was limited.
struct Stall {
  double since = -1.0;                  // s: the task's error last decreased (-1: never stalled)
  double time = -1.0;                   // s: detected, e_stalled raised
  std::string_view joint;               // the joint that limited the command most often meanwhile
  StallLimit limit = StallLimit::None;  // how it was limited (the last time)
  double error = 0.0;                   // the task's position_error + orientation_error then
  bool happened() const noexcept { return time >= 0.0; }
};

struct DeployOptions {
  const Registry* registry = nullptr;  // nullptr: builtin_registry()
  double period = 0.0;                 // s; 0: the driver's `period` property, else 0.001
  bool load_statecharts = true;        // false: tasks run as deployed, nothing coordinates
  std::size_t event_log_capacity = 4096;       // events kept by events() (older are dropped)
  std::size_t transition_log_capacity = 1024;  // transitions kept by transitions()
  // The driver type make_driver() builds when the model has no Driver entity ("": none).
  std::string fallback_driver = "itasc::SimulationDriver";
  // Stall detection: a task whose error has not decreased for this long (s) while the command
  // was limited (a joint at its position, velocity or acceleration limit) raises e_stalled and
  // e_<task>_stalled (TaskView::stall names the joint). 0: off.
  double stall_time = kDefaultStallTime;
};

// One task as the log and the command line see it (views into the engine's buffers).
struct TaskView {
  std::string_view name;
  bool feature_space = false;  // a VKC task (else joint space)
  bool enabled = true;
  double weight = 1.0;
  int priority = 1;
  std::span<const double> y;       // outputs
  std::span<const double> y_d;     // desired outputs
  std::span<const double> ydot_d;  // desired output velocities
  std::span<const double> error;   // y_d - y
  // Feature-space tasks: distance (m) and rotation angle (rad) between the pose of o2 the
  // setpoint asks for and the measured one; joint-space tasks: the largest |error|, and 0.
  double position_error = 0.0;
  double orientation_error = 0.0;
  // Feature-space tasks: distance and rotation angle between o1 and o2.
  double distance = 0.0;
  double angle = 0.0;
  // (comanip) Tasks whose controller takes a wrench: the external wrench on o2 as forces on the
  // outputs (CcInput::force); empty for the others.
  std::span<const double> force;
  // Its latest stall (Stall::happened() false when none), and whether it is still stalled (no
  // progress since).
  Stall stall;
  bool stalled = false;
};

// Log records view names the engine holds for its lifetime (nothing allocates when one is made).
struct TransitionRecord {
  double time = 0.0;
  std::string_view chart;  // "application", "itasc", or the task's name
  std::string_view from;   // fully qualified active leaf before ("" when entering)
  std::string_view to;     // after
  std::string_view where;  // "file:line" of the transition that entered `to` ("" when unknown)
};

struct EventRecord {
  double time = 0.0;
  std::string_view name;
};

// A bounded log: the newest `capacity` records, oldest first, and how many were dropped to
// make room. Records are numbered from 0 since deploy (total()), so a reader can follow it.
template <class T>
class RingLog {
 public:
  explicit RingLog(std::size_t capacity = 0) : items_(capacity) {}
  void push(const T& v) noexcept {
    if (items_.empty()) {
      ++total_;
      return;
    }
    items_[total_ % items_.size()] = v;
    ++total_;
  }
  std::size_t capacity() const noexcept { return items_.size(); }
  std::size_t size() const noexcept { return total_ < items_.size() ? total_ : items_.size(); }
  bool empty() const noexcept { return size() == 0; }
  std::size_t total() const noexcept { return total_; }  // pushed since deploy
  std::size_t dropped() const noexcept { return total_ - size(); }
  // The i-th record held, oldest first (i < size()).
  const T& operator[](std::size_t i) const noexcept { return at_number(dropped() + i); }
  const T& back() const noexcept { return at_number(total_ - 1); }
  // Record number k (dropped() <= k < total()).
  const T& at_number(std::size_t k) const noexcept { return items_[k % items_.size()]; }

 private:
  std::vector<T> items_;
  std::size_t total_ = 0;
};

// Where a fault of the control cycle came from (Engine::fault()).
enum class FaultSource : std::uint8_t {
  None,        // no fault
  Driver,      // the measurement (NaN/inf in q or qdot), or the caller's driver (Engine::halt)
  Generator,   // a setpoint generator's position or velocity
  Controller,  // a constraint controller's desired velocity, error or weights
  Solver,      // the solver failed at a level, or returned a non-finite command
  Statechart,  // an action raised an error or hit the sandbox's limits (a loop)
  Engine,      // kinematics, a Jacobian, or an invariant of the engine
};
std::string_view fault_source_name(FaultSource s) noexcept;  // "driver", "setpoint generator", ...

// The first fault of a run, latched: from the cycle it happened in on, every update() returns it
// and a zero command, and e_emergency has been raised to every statechart (the application's
// lifecycle enters its emergency state). Views into the engine (valid for its lifetime).
struct Fault {
  FaultSource source = FaultSource::None;
  StatusCode code = StatusCode::Ok;
  std::string_view name;  // the generator, task, joint or chart ("" when none applies)
  int index = -1;         // the output, joint or (solvers) level concerned, else -1
  double time = 0.0;      // s, the engine time of the cycle it happened in
  // "<source> '<name>': <what>", e.g. "setpoint generator 'approach' of task 'reach':
  // position[3] is NaN" (no time: see `time`).
  std::string_view message;
  bool active() const noexcept { return source != FaultSource::None; }
};

class Engine {
 public:
  [[nodiscard]] static std::unique_ptr<Engine> deploy(const model::Model& model, const DeployOptions& options,
                                        Diagnostics& diags);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // The robot boundary, sized for this deployment (values: the model's initial state).
  Measured make_measured() const;
  Command make_command() const;
  // What a driver of this deployment is given (DriverContext) and sees each period.
  const DriverContext& driver_context() const noexcept;
  DriverView driver_view() const noexcept;
  // Events the statecharts raise reach `driver` (nullptr: none), and the events it raises
  // reach the statecharts. Not owned; it must outlive the engine or be disconnected.
  void connect(Driver* driver) noexcept;
  // The type of the driver make_driver() builds ("" when none).
  std::string_view driver_type() const noexcept;

  // Takes the first measurement, enters the statecharts (each level's initial state) and
  // processes the events that raises. Working (or Finished, or what failed).
  Status start(const Measured& measured);
  // One control period: the measurement in, the command out. Working while the application
  // goes on, Finished when its application-level statechart reached its final state, Emergency
  // in its emergency state, else the fault. Every failure (NaN or inf measured, from a
  // generator, a controller or the solver; a solver failing at a level; a statechart action
  // failing) latches a fault (see fault()): the command is zero from that cycle on, and so is
  // it once the application is in its emergency state.
  Status update(const Measured& measured, Command& command) noexcept;

  // The latched fault (Fault::active() false while there is none).
  const Fault& fault() const noexcept;
  // The caller's own I/O failed (a driver that could not read or write): in place of this
  // period's update(), latch it as a fault of `source` (e.g. "driver 'pr2_driver' could not
  // read the robot"), raise e_emergency and return the fault's status. The period counts (time()
  // advances); its command is zero: the caller sends a zero command.
  Status halt(std::string_view source, const Status& cause) noexcept;

  double time() const noexcept;
  double period() const noexcept;
  // The application-level statechart reached a state it cannot leave (no outgoing transition).
  bool finished() const noexcept;
  // finished() in a state other than the emergency state.
  bool completed() const noexcept;
  std::string_view final_state() const noexcept;  // the application chart's active leaf

  // Run-time changes, as the statecharts make them (also callable from C++). Errors name the
  // problem (unknown task, priority that is no level of the model, ...).
  Outcome set_task_enabled(std::string_view task, bool enabled);
  Outcome set_task_weight(std::string_view task, double weight);
  Outcome set_task_priority(std::string_view task, int priority);
  Outcome start_generator(std::string_view generator);
  Outcome stop_generator(std::string_view generator);
  Outcome set_generator_goal(std::string_view generator, std::span<const double> goal);
  // Raises an event to every statechart and to the connected driver.
  void raise(std::string_view event);

  // Tools and tests: put the robots at `q` (all joints, stacked) and evaluate kinematics,
  // outputs and rows there without stepping time.
  Status set_configuration(std::span<const double> q);
  // The rows of task i as the tasks define them, A = C_q - C_f H J_q (outputs x joints, before
  // joint weighting), at the last evaluation.
  Eigen::MatrixXd task_rows(std::size_t i) const;

  // Introspection.
  std::span<const std::string> joint_names() const noexcept;         // robots' joints, stacked
  std::span<const double> q() const noexcept;
  std::span<const double> qdot() const noexcept;                     // last command
  std::span<const std::string> object_joint_names() const noexcept;  // "upper_drawer.upper_drawer_joint"
  std::span<const double> object_q() const noexcept;  // measured, or the engine's estimate
  std::span<const double> lower_limits() const noexcept;
  std::span<const double> upper_limits() const noexcept;
  std::size_t task_count() const noexcept;
  TaskView task(std::size_t i) const noexcept;
  // (comanip) The external wrench on each DriverContext::wrench_frames entry this period (zero
  // where the driver measured none).
  std::span<const Wrench> wrenches() const noexcept;
  std::vector<std::string> active_states() const;  // per chart: "itasc: root.running.reaching"
  std::vector<std::string> chart_names() const;
  // The deployed solver (its type() and the report() of the last cycle).
  const solver::Solver& solver() const noexcept;

  // Statechart transitions and events since deploy, the newest DeployOptions::*_log_capacity.
  const RingLog<TransitionRecord>& transitions() const noexcept;
  const RingLog<EventRecord>& events() const noexcept;
  // Called for each transition as it happens (the CLI prints them live).
  void on_transition(std::function<void(const TransitionRecord&)> fn);
  // Problems found while running (failed statechart actions), oldest first.
  const Diagnostics& runtime_diagnostics() const noexcept;

  struct Impl;
  const Impl& impl() const noexcept { return *impl_; }

 private:
  explicit Engine(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The registry's view as a verifier catalog (for model::load_and_check) and the verification
// passes the runtime adds: every component's properties checked against its type's specs.
model::Catalog runtime_catalog();

// The checks deploy() makes, as a verification pass for `itasc check`: every component's type in
// the registry, its properties (.cpf files and inline tables: unknown, ill-typed, missing, out of
// range, wrong sizes), frames, joint names, driver files. Deploys without statecharts (the fsm
// pass checks those) and discards the engine. Skipped when earlier passes found errors, as
// `itasc run` never deploys such a model.
model::VerificationPass deployment_pass();

// The Driver the model's Driver entity names (its `type`, inline or from its driver file), from
// the registry the engine was deployed with, with its checked properties; the fallback driver
// when the model has none. nullptr with a diagnostic when the type has no factory.
[[nodiscard]] std::unique_ptr<Driver> make_driver(const Engine& engine, Diagnostics& diags);

// Converts an inline config table of the model into a property source.
PropertySource inline_properties(const dsl::Value& table, std::string model_path,
                                 Diagnostics& diags);

}  // namespace itasc::runtime
