// Faults of the control cycle (fault.hpp): each failure is described once, naming its source
// (the joint, the generator, the task and its controller, the solver's level, the chart), and
// latched; the engine then commands zero velocity and raises e_emergency. Nothing here
// allocates: messages are formatted into the latch's fixed buffer.
#include "engine_impl.hpp"

namespace itasc::runtime {

std::string_view fault_source_name(FaultSource s) noexcept {
  switch (s) {
    case FaultSource::None: return "none";
    case FaultSource::Driver: return "driver";
    case FaultSource::Generator: return "setpoint generator";
    case FaultSource::Controller: return "constraint controller";
    case FaultSource::Solver: return "solver";
    case FaultSource::Statechart: return "statechart";
    case FaultSource::Engine: return "engine";
  }
  return "?";
}

using Impl = Engine::Impl;

void Impl::on_fault() noexcept {
  std::fill(qdot.begin(), qdot.end(), 0.0);
  qdot_prev.setZero();
  qdot_cmd.setZero();
  queue(emergency_event);
}

Status Impl::measured_fault(const Measured& m, const Status& cause) noexcept {
  const char* driver_name = context.name.empty() ? "(none)" : context.name.c_str();
  bool latched = false;
  if (cause.code == StatusCode::NotFinite && cause.index >= 0 &&
      static_cast<std::size_t>(cause.index) < joint_names.size() &&
      static_cast<std::size_t>(cause.index) < m.q.size()) {
    const std::size_t i = static_cast<std::size_t>(cause.index);
    const bool in_q = !std::isfinite(m.q[i]);
    const double v = in_q ? m.q[i] : m.qdot[i];
    latched = fault.set(FaultSource::Driver, cause.code, joint_names[i], cause.index, time,
                        "driver '%s': measured %s of joint '%s' is %s", driver_name,
                        in_q ? "position" : "velocity", joint_names[i].c_str(), non_finite_name(v));
  } else {
    latched = fault.set(FaultSource::Driver, cause.code, context.name, cause.index, time,
                        "driver '%s': %s", driver_name, cause.reason);
  }
  if (latched) on_fault();
  return fault.status();
}

Status Impl::controller_fault(const Task& t, const Status& cause) noexcept {
  if (fault.set(FaultSource::Controller, cause.code, t.name, cause.index, time,
                "constraint controller of task '%s' (%s): %s", t.name.c_str(),
                t.cc_type ? t.cc_type->name.c_str() : "?", cause.reason)) {
    on_fault();
  }
  return fault.status();
}

Status Impl::check_controller(const Task& t) noexcept {
  struct Output {
    const char* what;
    std::span<const double> v;
  };
  for (const Output& o : {Output{"ydot_d", t.ydot_d}, Output{"error", t.error},
                          Output{"weights", t.w}}) {
    const int i = first_non_finite(o.v);
    if (i < 0) continue;
    if (fault.set(FaultSource::Controller, StatusCode::NotFinite, t.name, i, time,
                  "constraint controller of task '%s' (%s): %s[%d] is %s", t.name.c_str(),
                  t.cc_type ? t.cc_type->name.c_str() : "?", o.what, i + 1,
                  non_finite_name(o.v[static_cast<std::size_t>(i)]))) {
      on_fault();
    }
    return fault.status();
  }
  return {};
}

Status Impl::check_generator(int gi) noexcept {
  const Generator& g = generators[static_cast<std::size_t>(gi)];
  struct Output {
    const char* what;
    std::span<const double> v;
  };
  for (const Output& o : {Output{"position", g.g->position()}, Output{"velocity", g.g->velocity()}}) {
    const int i = first_non_finite(o.v);
    if (i < 0) continue;
    if (fault.set(FaultSource::Generator, StatusCode::NotFinite, g.name, i, time,
                  "setpoint generator '%s' of task '%s': %s[%d] is %s", g.name.c_str(),
                  tasks[static_cast<std::size_t>(g.task)].name.c_str(), o.what, i + 1,
                  non_finite_name(o.v[static_cast<std::size_t>(i)]))) {
      on_fault();
    }
    return fault.status();
  }
  return {};
}

Status Impl::generator_fault(int gi, const Status& cause) noexcept {
  const Generator& g = generators[static_cast<std::size_t>(gi)];
  if (fault.set(FaultSource::Generator, cause.code, g.name, cause.index, time,
                "setpoint generator '%s' of task '%s': %s", g.name.c_str(),
                tasks[static_cast<std::size_t>(g.task)].name.c_str(), cause.reason)) {
    on_fault();
  }
  return fault.status();
}

Status Impl::solver_fault(const solver::Status& s) noexcept {
  const std::string_view type = solver->type();
  bool latched = false;
  if (s.ok() || s.level < 0 || static_cast<std::size_t>(s.level) >= priorities.size()) {
    // A command that is not finite, or a failure of no particular level: name the joint.
    int joint = -1;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(qdot_cmd[i])) {
        joint = i;
        break;
      }
    }
    if (joint >= 0) {
      latched = fault.set(FaultSource::Solver, StatusCode::SolverFailed, type, joint, time,
                          "solver %.*s: the command of joint '%s' is %s (%s: %.*s)",
                          static_cast<int>(type.size()), type.data(),
                          joint_names[static_cast<std::size_t>(joint)].c_str(),
                          non_finite_name(qdot_cmd[joint]), solver::to_string(s.code).data(),
                          static_cast<int>(s.reason.size()), s.reason.data());
    } else {
      latched = fault.set(FaultSource::Solver, StatusCode::SolverFailed, type, -1, time,
                          "solver %.*s: %s: %.*s", static_cast<int>(type.size()), type.data(),
                          solver::to_string(s.code).data(), static_cast<int>(s.reason.size()),
                          s.reason.data());
    }
  } else {
    latched = fault.set(FaultSource::Solver, StatusCode::SolverFailed, type, s.level, time,
                        "solver %.*s failed at priority level %d (priority %d): %s: %.*s",
                        static_cast<int>(type.size()), type.data(), s.level + 1,
                        priorities[static_cast<std::size_t>(s.level)],
                        solver::to_string(s.code).data(), static_cast<int>(s.reason.size()),
                        s.reason.data());
  }
  if (latched) on_fault();
  return fault.status();
}

Status Impl::engine_fault(const Status& cause, std::string_view task) noexcept {
  const bool latched =
      task.empty()
          ? fault.set(FaultSource::Engine, cause.code, "", cause.index, time, "%s: %s",
                      status_name(cause.code).data(), cause.reason)
          : fault.set(FaultSource::Engine, cause.code, task, cause.index, time,
                      "task '%.*s': %s: %s", static_cast<int>(task.size()), task.data(),
                      status_name(cause.code).data(), cause.reason);
  if (latched) on_fault();
  return fault.status();
}

void Impl::collect_chart_diagnostics() noexcept {
  for (ChartSlot& s : charts) {
    try {
      Diagnostics d = s.chart->take_diagnostics();
      if (d.empty()) continue;
      if (!fault.active()) {
        for (const Diagnostic& x : d.items()) {
          if (x.severity != Severity::Error) continue;
          const bool latched =
              x.where.known()
                  ? fault.set(FaultSource::Statechart, StatusCode::InvalidArgument, s.name, -1,
                              time, "statechart '%s': %s: %s (%s:%d)", s.name.c_str(),
                              x.path.c_str(), x.message.c_str(), x.where.file.c_str(),
                              x.where.line)
                  : fault.set(FaultSource::Statechart, StatusCode::InvalidArgument, s.name, -1,
                              time, "statechart '%s': %s: %s", s.name.c_str(), x.path.c_str(),
                              x.message.c_str());
          if (latched) on_fault();
          break;
        }
      }
      runtime_diags.append(d);
    } catch (...) {
      // Out of memory while keeping diagnostics: the fault is what matters.
      if (fault.set(FaultSource::Statechart, StatusCode::InternalError, s.name, -1, time,
                    "statechart '%s': its diagnostics could not be kept (out of memory?)",
                    s.name.c_str())) {
        on_fault();
      }
    }
  }
}

}  // namespace itasc::runtime
