// The Engine's public calls: the cycle (start/update), run-time changes, events, introspection
// and the model's driver, each a thin layer over the per-cycle functions of cycle.cpp on the
// engine's (const Deployment&, Data&).
#include "engine_impl.hpp"

namespace itasc::runtime {

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;

// ---------------------------------------------------------------------------------------------
// The checks deploy() makes as a verification pass; the model's driver.

model::Catalog runtime_catalog() { return builtin_registry().catalog(); }

model::VerificationPass deployment_pass() {
  return {"deployment", [](const model::Model& m, Diagnostics& diags) {
            if (diags.has_errors()) return;
            DeployOptions o;
            o.load_statecharts = false;
            (void)Engine::deploy(m, o, diags);
          }};
}

std::unique_ptr<Driver> make_driver(const Engine& engine, Diagnostics& diags) {
  const Deployment& D = *engine.impl().dep;
  if (!D.driver_type) {
    diags.error("app.drivers", "the model has no Driver entity and no fallback driver is set", {},
                "add a Driver{...} to the application, or set DeployOptions::fallback_driver");
    return nullptr;
  }
  if (!D.driver_type->make_driver) {
    diags.error(D.context.path,
                "driver type '" + D.driver_type->name + "' has no factory in the registry");
    return nullptr;
  }
  try {
    std::unique_ptr<Driver> drv = D.driver_type->make_driver(D.driver_config, D.context);
    if (!drv)
      diags.error(D.context.path, "driver type '" + D.driver_type->name + "' made no driver");
    return drv;
  } catch (const std::exception& ex) {
    diags.error(D.context.path,
                "driver type '" + D.driver_type->name + "' failed to start: " + ex.what());
    return nullptr;
  }
}

// ---------------------------------------------------------------------------------------------
// Run-time changes.

Outcome Engine::set_task_enabled(std::string_view task, bool enabled) {
  return runtime::set_task_enabled(*impl_->dep, impl_->data, task, enabled);
}
Outcome Engine::set_task_weight(std::string_view task, double weight) {
  return runtime::set_task_weight(*impl_->dep, impl_->data, task, weight);
}
Outcome Engine::set_task_priority(std::string_view task, int priority) {
  return runtime::set_task_priority(*impl_->dep, impl_->data, task, priority);
}
Outcome Engine::start_generator(std::string_view g) {
  return runtime::start_generator(*impl_->dep, impl_->data, g);
}
Outcome Engine::stop_generator(std::string_view g) {
  return runtime::stop_generator(*impl_->dep, impl_->data, g);
}
Outcome Engine::set_generator_goal(std::string_view g, std::span<const double> v) {
  return runtime::set_generator_goal(*impl_->dep, impl_->data, g, v);
}

void Engine::raise(std::string_view event) {
  Data& data = impl_->data;
  data.queue(data.intern(event));
  if (!data.in_step) data.process_events();
}

// ---------------------------------------------------------------------------------------------
// The cycle.

Measured Engine::make_measured() const {
  const Data& data = impl_->data;
  Measured m;
  m.q = data.q;
  m.qdot.assign(data.q.size(), 0.0);
  m.object_q = data.object_q;
  m.object_q_measured.assign(data.object_q.size(), 0);
  m.grasped.assign(impl_->dep->context.grasp_pairs.size(), 0);
  m.external_frames.assign(impl_->dep->externals.size(), Eigen::Isometry3d::Identity());
  m.external_frames_valid.assign(impl_->dep->externals.size(), 0);
  m.wrenches.assign(impl_->dep->context.wrench_frames.size(), Wrench::Zero());
  m.wrenches_valid.assign(impl_->dep->context.wrench_frames.size(), 0);
  return m;
}

Command Engine::make_command() const {
  Command c;
  c.qdot.assign(impl_->data.q.size(), 0.0);
  return c;
}

const DriverContext& Engine::driver_context() const noexcept { return impl_->dep->context; }
DriverView Engine::driver_view() const noexcept {
  DriverView v = impl_->data.view();
  v.engine = this;
  return v;
}
void Engine::connect(Driver* driver) noexcept { impl_->data.driver = driver; }
std::string_view Engine::driver_type() const noexcept {
  const Deployment& dep = *impl_->dep;
  return dep.driver_type ? std::string_view(dep.driver_type->name) : std::string_view();
}

namespace {

// A failure of evaluate_tasks (index: the task): the fault the controller or generator check
// latched, else one naming the task.
Status task_fault(const Deployment& dep, Data& data, const Status& r) noexcept {
  if (data.fault.active()) return data.fault.status();
  const bool named = r.index >= 0 && static_cast<std::size_t>(r.index) < dep.tasks.size();
  return engine_fault(dep, data, {r.code, r.reason, -1},
                      named ? std::string_view(dep.tasks[static_cast<std::size_t>(r.index)].name)
                            : std::string_view());
}

// "This Measured belongs to this engine": the sizes make_measured() gave it.
Status check_measured(const Deployment& dep, const Measured& m) noexcept {
  const auto n = static_cast<std::size_t>(dep.n);
  const std::size_t no = dep.object_initial.size();
  if (m.q.size() != n || m.qdot.size() != n) {
    return fail(StatusCode::WrongSize,
                "Measured: q and qdot must have Engine::joint_names().size() entries (use "
                "Engine::make_measured())");
  }
  if (m.object_q.size() != no || m.object_q_measured.size() != no) {
    return fail(StatusCode::WrongSize,
                "Measured: object_q and object_q_measured must have "
                "Engine::object_joint_names().size() entries (use Engine::make_measured())");
  }
  if (m.external_frames.size() != dep.externals.size() ||
      m.external_frames_valid.size() != dep.externals.size()) {
    return fail(StatusCode::WrongSize,
                "Measured: external_frames and external_frames_valid must have one entry per "
                "SceneElement located by External{...} (use Engine::make_measured())");
  }
  if (m.grasped.size() != dep.context.grasp_pairs.size()) {
    return fail(StatusCode::WrongSize,
                "Measured: grasped must have one entry per grasp pair (use "
                "Engine::make_measured())");
  }
  const std::size_t nw = dep.context.wrench_frames.size();
  if (m.wrenches.size() != nw || m.wrenches_valid.size() != nw) {
    return fail(StatusCode::WrongSize,
                "Measured: wrenches and wrenches_valid must have one entry per "
                "DriverContext::wrench_frames entry (use Engine::make_measured())");
  }
  for (std::size_t k = 0; k < nw; ++k) {
    if (m.wrenches_valid[k] && !m.wrenches[k].allFinite()) {
      // No index: measured_fault() reads an index as a joint's.
      return fail(StatusCode::NotFinite,
                  "Measured: an external wrench (Measured::wrenches) is not finite");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(m.q[i]) || !std::isfinite(m.qdot[i])) {
      return fail(StatusCode::NotFinite, "Measured: joint position or velocity not finite",
                  static_cast<int>(i));
    }
  }
  for (std::size_t j = 0; j < no; ++j) {
    if (m.object_q_measured[j] && !std::isfinite(m.object_q[j])) {
      return fail(StatusCode::NotFinite, "Measured: object joint position not finite",
                  static_cast<int>(j));
    }
  }
  return {};
}

// (comanip) This period's external wrenches: the measured ones, zero where there is none.
void take_wrenches(Data& data, const Measured& m) noexcept {
  for (std::size_t k = 0; k < data.wrenches.size(); ++k) {
    data.wrenches[k] = m.wrenches_valid[k] ? m.wrenches[k] : Wrench::Zero();
  }
}

}  // namespace

Status Engine::start(const Measured& measured) {
  const Deployment& dep = *impl_->dep;
  Data& data = impl_->data;
  Status r = belongs_to(dep, data);
  if (!r.ok()) return r;
  r = check_measured(dep, measured);
  if (!r.ok()) return measured_fault(dep, data, measured, r);
  std::copy(measured.q.begin(), measured.q.end(), data.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), data.qdot.begin());
  for (int i = 0; i < dep.n; ++i) data.qdot_prev[i] = measured.qdot[i];
  take_wrenches(data, measured);
  // Outputs at the initial configuration, so that generators started while entering start
  // from where the tasks are.
  r = evaluate_kinematics(dep, data, &measured);
  // (ros, added) An External location without `initial` needs the driver's pose to start.
  for (std::size_t k = 0; r.ok() && k < dep.externals.size(); ++k) {
    if (!dep.externals[k].has_initial && !data.external_seen[k]) {
      r = fail(StatusCode::NotConfigured,
               "a SceneElement located by External{...} without `initial` has no pose: the "
               "driver measured none (DriverContext::external_frames)",
               static_cast<int>(k));
    }
  }
  if (r.ok()) r = evaluate_tasks(dep, data, /*enabled_only=*/false);
  if (!r.ok()) return task_fault(dep, data, r);
  data.started = true;
  data.in_step = true;
  if (!data.charts.empty()) {
    // A failed action or an event limit: the charts' diagnostics, collected here, say which.
    (void)data.bus.run_all();
    data.collect_chart_diagnostics();
  }
  data.in_step = false;
  if (!data.pending.empty()) data.process_events();
  data.saturation.blend_pending = -1.0;  // the first cycle solves what start() set up
  if (data.fault.active()) return data.fault.status();
  return data.outcome();
}

namespace {

// One control period (Engine::update without the fault latch around it).
Status run_cycle(const Deployment& dep, Data& data, const Measured& measured,
                 Command& command) noexcept {
  Status r = check_measured(dep, measured);
  if (!r.ok()) return measured_fault(dep, data, measured, r);
  std::copy(measured.q.begin(), measured.q.end(), data.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), data.qdot.begin());
  take_wrenches(data, measured);
  r = evaluate_kinematics(dep, data, &measured);
  if (!r.ok()) return r;
  r = evaluate_tasks(dep, data, /*enabled_only=*/true);
  if (!r.ok()) return task_fault(dep, data, r);
  if (dep.uses_bounds) {
    r = set_bounds(dep, data);
    if (!r.ok()) return r;
  }
  const solver::Status s = data.solver->solve(*data.problem, data.qdot_cmd);
  data.qdot_cmd.array() *= dep.joint_scale.array();
  if (s.code == solver::StatusCode::InvalidInput || s.code == solver::StatusCode::NotSupported ||
      !data.qdot_cmd.allFinite()) {
    return solver_fault(dep, data, s);
  }
  blend_command(dep, data);
  r = limit_command(dep, data);
  if (!r.ok()) return r;
  data.qdot_prev = data.qdot_cmd;
  for (int i = 0; i < dep.n; ++i) {
    data.qdot[i] = data.qdot_cmd[i];
    command.qdot[i] = data.qdot_cmd[i];
  }

  r = step_generators(dep, data);
  if (!r.ok()) return r;
  for (std::size_t i = 0; i < dep.tasks.size(); ++i) monitor(dep, data, i);
  watch_progress(dep, data);
  if (data.driver != nullptr) {
    try {
      data.driver->poll_events(data.sink);  // events from outside, e.g. the ROS driver's topic
    } catch (...) {
      return fail(StatusCode::DriverFailed,
                  "the driver's events could not be queued (out of memory?)");
    }
  }
  if (!data.pending.empty()) {
    try {
      data.process_events();
    } catch (...) {
      return fail(StatusCode::DriverFailed, "statechart step failed (out of memory?)");
    }
  }
  return data.outcome();
}

}  // namespace

Status Engine::update(const Measured& measured, Command& command) noexcept {
  const Deployment& dep = *impl_->dep;
  Data& data = impl_->data;
  if (!data.started) return fail(StatusCode::NotConfigured, "Engine::update before Engine::start");
  if (command.qdot.size() != data.q.size()) {
    return fail(StatusCode::WrongSize,
                "Command: qdot must have Engine::joint_names().size() entries (use "
                "Engine::make_command())");
  }
  std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
  // Latched: zero velocity and the fault, every cycle from the one it happened in on.
  if (data.fault.active()) return data.fault.status();
  if (const Status b = belongs_to(dep, data); !b.ok()) return b;
  // The time of this cycle: its faults, events and transitions carry it.
  data.time += dep.period;
  Status r = run_cycle(dep, data, measured, command);
  if (r.failed() && r.code != StatusCode::Emergency && !data.fault.active()) {
    r = engine_fault(dep, data, r);
  }
  if (data.fault.active()) {
    // The safe state, from this cycle on: zero velocity (also over what the cycle computed
    // before it failed), e_emergency to the statecharts.
    std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
    if (!data.pending.empty() && !data.in_step) {
      try {
        data.process_events();
      } catch (...) {
        // The emergency could not reach the statecharts; the zero command and the fault stand.
      }
    }
    return data.fault.status();
  }
  if (r.code == StatusCode::Emergency) {
    // In the emergency state the robot stands still, whatever the tasks ask.
    std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
    std::fill(data.qdot.begin(), data.qdot.end(), 0.0);
    data.qdot_prev.setZero();
  }
  return r;
}

const Fault& Engine::fault() const noexcept { return impl_->data.fault.fault; }

Status Engine::halt(std::string_view source, const Status& cause) noexcept {
  Data& data = impl_->data;
  if (data.fault.active()) return data.fault.status();
  data.time += impl_->dep->period;  // the period whose command is the zero command
  if (data.fault.set(FaultSource::Driver, cause.code, source, cause.index, data.time, "%.*s: %s",
                     static_cast<int>(source.size()), source.data(), cause.reason)) {
    data.on_fault();
    if (!data.in_step) {
      try {
        data.process_events();
      } catch (...) {
        // As in update(): the zero command and the fault stand.
      }
    }
  }
  return data.fault.status();
}

Status Engine::set_configuration(std::span<const double> q) {
  const Deployment& dep = *impl_->dep;
  Data& data = impl_->data;
  if (q.size() != data.q.size()) {
    return fail(StatusCode::WrongSize, "set_configuration: q must have one entry per joint");
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) return fail(StatusCode::NotFinite, "set_configuration: q not finite");
    data.q[i] = std::clamp(q[i], dep.lower[i], dep.upper[i]);
    data.qdot[i] = 0.0;
    data.qdot_prev[static_cast<Eigen::Index>(i)] = 0.0;
  }
  Status r = evaluate_kinematics(dep, data, nullptr);
  if (r.ok()) r = evaluate_tasks(dep, data, /*enabled_only=*/false);
  return r;
}

Eigen::MatrixXd Engine::task_rows(std::size_t i) const {
  const Deployment& dep = *impl_->dep;
  if (i >= dep.tasks.size()) return {};
  const Deployment::Task& dt = dep.tasks[i];
  if (dt.feature) return impl_->data.tasks[i].A;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dt.m, dep.n);
  const int offset = dep.entities[dt.robot].offset;
  for (int k = 0; k < dt.m; ++k) A(k, offset + k) = 1.0;
  return A;
}

// ---------------------------------------------------------------------------------------------
// Introspection.

double Engine::time() const noexcept { return impl_->data.time; }
double Engine::period() const noexcept { return impl_->dep->period; }

std::string_view Engine::final_state() const noexcept {
  const Data& data = impl_->data;
  if (data.app_chart < 0) return {};
  return data.charts[data.app_chart].chart->active_leaf_fqn();
}

bool Engine::finished() const noexcept { return impl_->data.finished(); }

bool Engine::completed() const noexcept {
  return impl_->data.finished() && !impl_->data.in_emergency();
}

std::span<const std::string> Engine::joint_names() const noexcept {
  return impl_->dep->joint_names;
}
std::span<const double> Engine::q() const noexcept { return impl_->data.q; }
std::span<const double> Engine::qdot() const noexcept { return impl_->data.qdot; }
std::span<const std::string> Engine::object_joint_names() const noexcept {
  return impl_->dep->object_joint_names;
}
std::span<const double> Engine::object_q() const noexcept { return impl_->data.object_q; }
std::span<const double> Engine::lower_limits() const noexcept { return impl_->dep->lower; }
std::span<const double> Engine::upper_limits() const noexcept { return impl_->dep->upper; }
std::size_t Engine::task_count() const noexcept { return impl_->dep->tasks.size(); }

TaskView Engine::task(std::size_t i) const noexcept {
  TaskView v;
  // An index out of range is a caller's bug: an empty view, never a read out of bounds.
  if (i >= impl_->dep->tasks.size()) return v;
  const Deployment::Task& dt = impl_->dep->tasks[i];
  const Data::Task& t = impl_->data.tasks[i];
  v.name = dt.name;
  v.feature_space = dt.feature;
  v.enabled = t.enabled;
  v.weight = t.weight;
  v.priority = t.priority;
  v.y = t.y;
  v.y_d = t.y_d;
  v.ydot_d = t.ydot_d;
  v.error = t.error;
  v.position_error = t.pos_err;
  v.orientation_error = t.rot_err;
  v.distance = t.dist;
  v.angle = t.angle;
  v.force = t.force;
  const StallWatch::Task& w = impl_->data.stall.tasks[i];
  v.stall = w.last;
  v.stalled = w.stalled;
  return v;
}

std::span<const Wrench> Engine::wrenches() const noexcept { return impl_->data.wrenches; }

std::vector<std::string> Engine::active_states() const {
  std::vector<std::string> out;
  for (const Data::ChartSlot& s : impl_->data.charts) {
    out.push_back(s.name + ": " + std::string(s.chart->active_leaf_fqn()));
  }
  return out;
}

std::vector<std::string> Engine::chart_names() const {
  std::vector<std::string> out;
  for (const Data::ChartSlot& s : impl_->data.charts) out.push_back(s.name);
  return out;
}

const solver::Solver& Engine::solver() const noexcept { return *impl_->data.solver; }
const RingLog<TransitionRecord>& Engine::transitions() const noexcept {
  return impl_->data.transitions;
}
const RingLog<EventRecord>& Engine::events() const noexcept { return impl_->data.events; }
void Engine::on_transition(std::function<void(const TransitionRecord&)> fn) {
  impl_->data.on_transition = std::move(fn);
}
const Diagnostics& Engine::runtime_diagnostics() const noexcept {
  return impl_->data.runtime_diags;
}

}  // namespace itasc::runtime
