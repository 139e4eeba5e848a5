#include "engine_impl.hpp"

namespace itasc::runtime {

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;


// ---------------------------------------------------------------------------------------------
// Run-time changes (static helpers so that host functions can reach them through Impl).

Outcome Engine::Impl::set_enabled(std::string_view task, bool on) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  Impl::Task& t = E.tasks[ti];
  t.enabled = on;
  t.converged = false;
  E.activate(t, t.level, on && t.weight > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::set_weight(std::string_view task, double w) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  if (!(w >= 0.0) || !std::isfinite(w)) {
    return Outcome::failure("weight of task '" + std::string(task) +
                            "' must be a finite number >= 0");
  }
  Impl::Task& t = E.tasks[ti];
  t.weight = w;
  E.activate(t, t.level, t.enabled && w > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::set_priority(std::string_view task, int p) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  const auto it = std::find(E.priorities.begin(), E.priorities.end(), p);
  if (it == E.priorities.end()) {
    return Outcome::failure("priority " + std::to_string(p) +
                            " is not a level of this model (levels: " + E.level_list() + ")");
  }
  Impl::Task& t = E.tasks[ti];
  E.activate(t, t.level, false);
  t.level = static_cast<int>(it - E.priorities.begin());
  t.priority = p;
  E.activate(t, t.level, t.enabled && t.weight > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::start_gen(std::string_view g) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  const Status s = E.start_generator_at(gi);
  if (!s.ok()) return Outcome::failure(s.reason, s.code);
  return Outcome::success();
}

Outcome Engine::Impl::stop_gen(std::string_view g) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  E.generators[gi].g->stop();
  return Outcome::success();
}

Outcome Engine::Impl::goal(std::string_view g, std::span<const double> v) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  const Status r = E.generators[gi].g->set_goal(v);
  if (!r.ok()) return Outcome::failure(r.reason, r.code);
  E.generators[gi].was_finished = false;
  E.tasks[E.generators[gi].task].converged = false;
  return Outcome::success();
}

Outcome Engine::set_task_enabled(std::string_view task, bool enabled) {
  return impl_->set_enabled(task, enabled);
}
Outcome Engine::set_task_weight(std::string_view task, double weight) {
  return impl_->set_weight(task, weight);
}
Outcome Engine::set_task_priority(std::string_view task, int priority) {
  return impl_->set_priority(task, priority);
}
Outcome Engine::start_generator(std::string_view g) { return impl_->start_gen(g); }
Outcome Engine::stop_generator(std::string_view g) { return impl_->stop_gen(g); }
Outcome Engine::set_generator_goal(std::string_view g, std::span<const double> v) {
  return impl_->goal(g, v);
}

void Engine::raise(std::string_view event) {
  impl_->queue(impl_->intern(event));
  if (!impl_->in_step) impl_->process_events();
}

// ---------------------------------------------------------------------------------------------
// The cycle.

Measured Engine::make_measured() const {
  const Impl& E = *impl_;
  Measured m;
  m.q = E.q;
  m.qdot.assign(E.q.size(), 0.0);
  m.object_q = E.object_q;
  m.object_q_measured.assign(E.object_q.size(), 0);
  m.grasped.assign(E.context.grasp_pairs.size(), 0);
  return m;
}

Command Engine::make_command() const {
  Command c;
  c.qdot.assign(impl_->q.size(), 0.0);
  return c;
}

const DriverContext& Engine::driver_context() const noexcept { return impl_->context; }
DriverView Engine::driver_view() const noexcept {
  DriverView v = impl_->view();
  v.engine = this;
  return v;
}
void Engine::connect(Driver* driver) noexcept { impl_->driver = driver; }
std::string_view Engine::driver_type() const noexcept {
  return impl_->driver_type ? std::string_view(impl_->driver_type->name) : std::string_view();
}

namespace {

// "This Measured belongs to this engine": the sizes make_measured() gave it.
Status check_measured(const Engine::Impl& E, const Measured& m) noexcept {
  const std::size_t n = E.q.size(), no = E.object_q.size();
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
  if (m.grasped.size() != E.context.grasp_pairs.size()) {
    return fail(StatusCode::WrongSize,
                "Measured: grasped must have one entry per grasp pair (use "
                "Engine::make_measured())");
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

}  // namespace

Status Engine::start(const Measured& measured) {
  Impl& E = *impl_;
  Status r = check_measured(E, measured);
  if (!r.ok()) return r;
  std::copy(measured.q.begin(), measured.q.end(), E.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), E.qdot.begin());
  for (int i = 0; i < E.n; ++i) E.qdot_prev[i] = measured.qdot[i];
  if (!E.sink) {
    Impl* ip = &E;
    E.sink = [ip](std::string_view ev) { ip->queue(ip->intern(ev), true); };
  }
  // Outputs at the initial configuration, so that generators started while entering start
  // from where the tasks are.
  r = E.kinematics(&measured);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok()) r = E.task_rows(t);
    if (!r.ok()) return r;
  }
  E.started = true;
  E.in_step = true;
  if (!E.charts.empty()) {
    E.bus.run_all();
    for (Impl::ChartSlot& s : E.charts) E.runtime_diags.append(s.chart->take_diagnostics());
  }
  E.in_step = false;
  if (!E.pending.empty()) E.process_events();
  return E.outcome();
}

Status Engine::update(const Measured& measured, Command& command) noexcept {
  Impl& E = *impl_;
  if (!E.started) return fail(StatusCode::NotConfigured, "Engine::update before Engine::start");
  if (command.qdot.size() != E.q.size()) {
    return fail(StatusCode::WrongSize,
                "Command: qdot must have Engine::joint_names().size() entries (use "
                "Engine::make_command())");
  }
  std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
  Status r = check_measured(E, measured);
  if (!r.ok()) return r;
  std::copy(measured.q.begin(), measured.q.end(), E.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), E.qdot.begin());
  r = E.kinematics(&measured);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok() && t.enabled) r = E.task_rows(t);
    if (!r.ok()) return {r.code, r.reason, static_cast<int>(&t - E.tasks.data())};
  }
  if (E.uses_bounds) {
    Eigen::Map<const Eigen::VectorXd> qv(E.q.data(), E.n);
    solver::set_joint_bounds(*E.problem, qv, E.limits, E.period);
    // Acceleration limits as bounds around the last command. Where they and the position
    // bounds leave nothing, the acceleration wins (the step after the solve enforces it anyway).
    for (int i = 0; i < E.n; ++i) {
      const double reach = E.amax[i] * E.period;
      const double lo = E.qdot_prev[i] - reach, hi = E.qdot_prev[i] + reach;
      double& bmin = E.problem->qdot_min[i];
      double& bmax = E.problem->qdot_max[i];
      if (hi < bmin) {
        bmin = bmax = hi;
      } else if (lo > bmax) {
        bmin = bmax = lo;
      } else {
        bmin = std::max(bmin, lo);
        bmax = std::min(bmax, hi);
      }
    }
    E.problem->qdot_min.array() /= E.joint_scale.array();
    E.problem->qdot_max.array() /= E.joint_scale.array();
  }
  const solver::Status s = E.solver->solve(*E.problem, E.qdot_cmd);
  E.qdot_cmd.array() *= E.joint_scale.array();
  if (s.code == solver::StatusCode::InvalidInput || s.code == solver::StatusCode::NotSupported ||
      !E.qdot_cmd.allFinite()) {
    return fail(StatusCode::SolverFailed, s.reason.data(), s.level);
  }
  // Keep every joint within its (scaled) velocity limit by slowing the whole motion down
  // uniformly: the direction the tasks asked for is kept.
  double scale = 1.0;
  for (int i = 0; i < E.n; ++i) {
    const double v = std::abs(E.qdot_cmd[i]);
    if (v * scale > E.vmax[i]) scale = E.vmax[i] / v;
  }
  scale *= 1.0 - 1e-12;  // stay inside the limit after rounding
  if (scale < 1.0) E.qdot_cmd *= scale;
  // Acceleration limits, for every solver: the change from the last command is shortened
  // uniformly until every joint's change is within amax * period (the direction of the change
  // is kept; a convex combination of two commands within the velocity limits stays within them).
  double accel_scale = 1.0;
  for (int i = 0; i < E.n; ++i) {
    const double d = std::abs(E.qdot_cmd[i] - E.qdot_prev[i]);
    const double reach = E.amax[i] * E.period;
    if (d * accel_scale > reach) accel_scale = reach / d;
  }
  accel_scale *= 1.0 - 1e-12;  // stay inside the limit after rounding
  if (accel_scale < 1.0) {
    for (int i = 0; i < E.n; ++i) {
      E.qdot_cmd[i] = E.qdot_prev[i] + accel_scale * (E.qdot_cmd[i] - E.qdot_prev[i]);
    }
  }
  E.qdot_prev = E.qdot_cmd;
  for (int i = 0; i < E.n; ++i) {
    E.qdot[i] = E.qdot_cmd[i];
    command.qdot[i] = E.qdot_cmd[i];
  }

  for (std::size_t gi = 0; gi < E.generators.size(); ++gi) {
    Impl::Generator& g = E.generators[gi];
    if (!g.started) continue;
    r = g.g->step(E.period);
    if (!r.ok()) return {r.code, r.reason, static_cast<int>(gi)};
    if (g.g->finished() && !g.was_finished) E.queue(g.finished_event);
    g.was_finished = g.g->finished();
  }
  for (std::size_t i = 0; i < E.tasks.size(); ++i) E.monitor(static_cast<int>(i));
  E.time += E.period;
  if (E.driver != nullptr) {
    try {
      E.driver->poll_events(E.sink);  // events from outside, e.g. the ROS driver's topic
    } catch (...) {
      return fail(StatusCode::DriverFailed,
                  "the driver's events could not be queued (out of memory?)");
    }
  }
  if (!E.pending.empty()) {
    try {
      E.process_events();
    } catch (...) {
      return fail(StatusCode::DriverFailed, "statechart step failed (out of memory?)");
    }
  }
  return E.outcome();
}

Status Engine::set_configuration(std::span<const double> q) {
  Impl& E = *impl_;
  if (q.size() != E.q.size()) {
    return fail(StatusCode::WrongSize, "set_configuration: q must have one entry per joint");
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) return fail(StatusCode::NotFinite, "set_configuration: q not finite");
    E.q[i] = std::clamp(q[i], E.lower[i], E.upper[i]);
    E.qdot[i] = 0.0;
    E.qdot_prev[static_cast<Eigen::Index>(i)] = 0.0;
  }
  Status r = E.kinematics(nullptr);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok()) r = E.task_rows(t);
    if (!r.ok()) return r;
  }
  return {};
}

Eigen::MatrixXd Engine::task_rows(std::size_t i) const {
  const Impl::Task& t = impl_->tasks[i];
  if (t.feature) return t.A;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(t.m, impl_->n);
  const int offset = impl_->entities[t.robot].offset;
  for (int k = 0; k < t.m; ++k) A(k, offset + k) = 1.0;
  return A;
}

// ---------------------------------------------------------------------------------------------
// Introspection.

double Engine::time() const noexcept { return impl_->time; }
double Engine::period() const noexcept { return impl_->period; }

std::string_view Engine::final_state() const noexcept {
  const Impl& E = *impl_;
  if (E.app_chart < 0) return {};
  return E.charts[E.app_chart].chart->active_leaf_fqn();
}

bool Engine::finished() const noexcept { return impl_->finished(); }

bool Engine::completed() const noexcept { return impl_->finished() && !impl_->in_emergency(); }

std::span<const std::string> Engine::joint_names() const noexcept { return impl_->joint_names; }
std::span<const double> Engine::q() const noexcept { return impl_->q; }
std::span<const double> Engine::qdot() const noexcept { return impl_->qdot; }
std::span<const std::string> Engine::object_joint_names() const noexcept {
  return impl_->object_joint_names;
}
std::span<const double> Engine::object_q() const noexcept { return impl_->object_q; }
std::span<const double> Engine::lower_limits() const noexcept { return impl_->lower; }
std::span<const double> Engine::upper_limits() const noexcept { return impl_->upper; }
std::size_t Engine::task_count() const noexcept { return impl_->tasks.size(); }

TaskView Engine::task(std::size_t i) const noexcept {
  const Impl::Task& t = impl_->tasks[i];
  TaskView v;
  v.name = t.name;
  v.feature_space = t.feature;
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
  return v;
}

std::vector<std::string> Engine::active_states() const {
  std::vector<std::string> out;
  for (const Impl::ChartSlot& s : impl_->charts) {
    out.push_back(s.name + ": " + std::string(s.chart->active_leaf_fqn()));
  }
  return out;
}

std::vector<std::string> Engine::chart_names() const {
  std::vector<std::string> out;
  for (const Impl::ChartSlot& s : impl_->charts) out.push_back(s.name);
  return out;
}

const solver::Solver& Engine::solver() const noexcept { return *impl_->solver; }
const RingLog<TransitionRecord>& Engine::transitions() const noexcept {
  return impl_->transitions;
}
const RingLog<EventRecord>& Engine::events() const noexcept { return impl_->events; }
void Engine::on_transition(std::function<void(const TransitionRecord&)> fn) {
  impl_->on_transition = std::move(fn);
}
const Diagnostics& Engine::runtime_diagnostics() const noexcept { return impl_->runtime_diags; }


}  // namespace itasc::runtime

