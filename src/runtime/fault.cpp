// Faults of the control cycle (fault.hpp): each failure is described once, naming its source
// (the joint, the generator, the task and its controller, the solver's level, the chart), and
// latched; the engine then commands zero velocity and raises e_emergency. Nothing here
// allocates: messages are formatted into the latch's fixed buffer.
#include "engine_impl.hpp"

namespace itasc::runtime {

std::string_view fault_source_name(FaultSource s) noexcept {
  switch (s) {
    case FaultSource::None:
      return "none";
    case FaultSource::Driver:
      return "driver";
    case FaultSource::Generator:
      return "setpoint generator";
    case FaultSource::Controller:
      return "constraint controller";
    case FaultSource::Solver:
      return "solver";
    case FaultSource::Statechart:
      return "statechart";
    case FaultSource::Engine:
      return "engine";
  }
  return "?";
}

void Data::on_fault() noexcept {
  std::fill(qdot.begin(), qdot.end(), 0.0);
  qdot_prev.setZero();
  qdot_cmd.setZero();
  queue(deployment->emergency_event);
}

Status measured_fault(const Deployment& dep, Data& data, const Measured& m,
                      const Status& cause) noexcept {
  const char* driver_name = dep.context.name.empty() ? "(none)" : dep.context.name.c_str();
  bool latched = false;
  if (cause.code == StatusCode::NotFinite && cause.index >= 0 &&
      static_cast<std::size_t>(cause.index) < dep.joint_names.size() &&
      static_cast<std::size_t>(cause.index) < m.q.size()) {
    const std::size_t i = static_cast<std::size_t>(cause.index);
    const bool in_q = !std::isfinite(m.q[i]);
    const double v = in_q ? m.q[i] : m.qdot[i];
    latched = data.fault.set(FaultSource::Driver, cause.code, dep.joint_names[i], cause.index,
                             data.time, "driver '%s': measured %s of joint '%s' is %s", driver_name,
                             in_q ? "position" : "velocity", dep.joint_names[i].c_str(),
                             non_finite_name(v));
  } else {
    latched = data.fault.set(FaultSource::Driver, cause.code, dep.context.name, cause.index,
                             data.time, "driver '%s': %s", driver_name, cause.reason);
  }
  if (latched) data.on_fault();
  return data.fault.status();
}

Status controller_fault(const Deployment& dep, Data& data, std::size_t ti,
                        const Status& cause) noexcept {
  const Deployment::Task& t = dep.tasks[ti];
  if (data.fault.set(FaultSource::Controller, cause.code, t.name, cause.index, data.time,
                     "constraint controller of task '%s' (%s): %s", t.name.c_str(),
                     t.cc_type ? t.cc_type->name.c_str() : "?", cause.reason)) {
    data.on_fault();
  }
  return data.fault.status();
}

namespace {
struct Output {
  const char* what;
  std::span<const double> v;
};
}  // namespace

Status check_controller(const Deployment& dep, Data& data, std::size_t ti) noexcept {
  const Deployment::Task& dt = dep.tasks[ti];
  const Data::Task& t = data.tasks[ti];
  for (const Output& o :
       {Output{"ydot_d", t.ydot_d}, Output{"error", t.error}, Output{"weights", t.w}}) {
    const int i = first_non_finite(o.v);
    if (i < 0) continue;
    if (data.fault.set(FaultSource::Controller, StatusCode::NotFinite, dt.name, i, data.time,
                       "constraint controller of task '%s' (%s): %s[%d] is %s", dt.name.c_str(),
                       dt.cc_type ? dt.cc_type->name.c_str() : "?", o.what, i + 1,
                       non_finite_name(o.v[static_cast<std::size_t>(i)]))) {
      data.on_fault();
    }
    return data.fault.status();
  }
  return {};
}

Status check_generator(const Deployment& dep, Data& data, std::size_t gi) noexcept {
  const Deployment::Generator& dg = dep.generators[gi];
  const SetpointGenerator& g = *data.generators[gi].g;
  for (const Output& o : {Output{"position", g.position()}, Output{"velocity", g.velocity()}}) {
    const int i = first_non_finite(o.v);
    if (i < 0) continue;
    if (data.fault.set(FaultSource::Generator, StatusCode::NotFinite, dg.name, i, data.time,
                       "setpoint generator '%s' of task '%s': %s[%d] is %s", dg.name.c_str(),
                       dep.tasks[static_cast<std::size_t>(dg.task)].name.c_str(), o.what, i + 1,
                       non_finite_name(o.v[static_cast<std::size_t>(i)]))) {
      data.on_fault();
    }
    return data.fault.status();
  }
  return {};
}

Status generator_fault(const Deployment& dep, Data& data, std::size_t gi,
                       const Status& cause) noexcept {
  const Deployment::Generator& dg = dep.generators[gi];
  if (data.fault.set(FaultSource::Generator, cause.code, dg.name, cause.index, data.time,
                     "setpoint generator '%s' of task '%s': %s", dg.name.c_str(),
                     dep.tasks[static_cast<std::size_t>(dg.task)].name.c_str(), cause.reason)) {
    data.on_fault();
  }
  return data.fault.status();
}

Status solver_fault(const Deployment& dep, Data& data, const solver::Status& s) noexcept {
  const std::string_view type = data.solver->type();
  const std::string_view code = solver::to_string(s.code);
  bool latched = false;
  if (s.ok() || s.level < 0 || static_cast<std::size_t>(s.level) >= dep.priorities.size()) {
    // A command that is not finite, or a failure of no particular level: name the joint.
    int joint = -1;
    for (int i = 0; i < dep.n; ++i) {
      if (!std::isfinite(data.qdot_cmd[i])) {
        joint = i;
        break;
      }
    }
    if (joint >= 0) {
      latched =
          data.fault.set(FaultSource::Solver, StatusCode::SolverFailed, type, joint, data.time,
                         "solver %.*s: the command of joint '%s' is %s (%.*s: %.*s)",
                         static_cast<int>(type.size()), type.data(),
                         dep.joint_names[static_cast<std::size_t>(joint)].c_str(),
                         non_finite_name(data.qdot_cmd[joint]), static_cast<int>(code.size()),
                         code.data(), static_cast<int>(s.reason.size()), s.reason.data());
    } else {
      latched = data.fault.set(FaultSource::Solver, StatusCode::SolverFailed, type, -1, data.time,
                               "solver %.*s: %.*s: %.*s", static_cast<int>(type.size()),
                               type.data(), static_cast<int>(code.size()), code.data(),
                               static_cast<int>(s.reason.size()), s.reason.data());
    }
  } else {
    latched = data.fault.set(
        FaultSource::Solver, StatusCode::SolverFailed, type, s.level, data.time,
        "solver %.*s failed at priority level %d (priority %d): %.*s: %.*s",
        static_cast<int>(type.size()), type.data(), s.level + 1,
        dep.priorities[static_cast<std::size_t>(s.level)], static_cast<int>(code.size()),
        code.data(), static_cast<int>(s.reason.size()), s.reason.data());
  }
  if (latched) data.on_fault();
  return data.fault.status();
}

Status engine_fault(const Deployment&, Data& data, const Status& cause,
                    std::string_view task) noexcept {
  const std::string_view code = status_name(cause.code);
  const bool latched =
      task.empty()
          ? data.fault.set(FaultSource::Engine, cause.code, "", cause.index, data.time, "%.*s: %s",
                           static_cast<int>(code.size()), code.data(), cause.reason)
          : data.fault.set(FaultSource::Engine, cause.code, task, cause.index, data.time,
                           "task '%.*s': %.*s: %s", static_cast<int>(task.size()), task.data(),
                           static_cast<int>(code.size()), code.data(), cause.reason);
  if (latched) data.on_fault();
  return data.fault.status();
}

void Data::collect_chart_diagnostics() noexcept {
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
                              x.path.c_str(), x.message.c_str(), x.where.file.c_str(), x.where.line)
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
