// `itasc run app.lua`: verify, deploy, and drive the engine with the Driver the model names
// (one caller of the engine's library API: it owns the loop read -> update -> write), report.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/load.hpp"
#include "itasc/model/model.hpp"
#include "itasc/report/report.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::cli {
namespace {

constexpr std::string_view kUsageText =
    "usage: itasc run <app.lua> [--duration S] [--period S] [--realtime] [--log FILE]\n"
    "                 [--report FILE.html] [--stall-time S] [--quiet]\n"
    "\n"
    "Verifies the model (and refuses to run it when there are errors, printing them), deploys\n"
    "every component from the registry, and executes it with the driver the model's Driver\n"
    "names (itasc::SimulationDriver: the built-in kinematic simulation). Prints each\n"
    "statechart transition with its time, each task's error at the end, and whether the\n"
    "application completed (its application-level statechart reached its final state).\n"
    "\n"
    "  --duration S   run at most S seconds (0 < S <= 86400; default: until the application's\n"
    "                 final state, at most 600 s); the run ends earlier when it reaches it\n"
    "  --period S     control period in seconds (1e-6 <= S <= 1; default: the driver's period,\n"
    "                 else 0.001); at most 1e8 cycles in all\n"
    "  --realtime     pace the loop to the wall clock (default: as fast as possible)\n"
    "  --log FILE     write every cycle to FILE: .csv (a header row, then one row per cycle) or\n"
    "                 .jsonl (one JSON object per cycle): time, q, qdot, object joints, each\n"
    "                 task's outputs, desired values and errors, active states, events\n"
    "  --report FILE  write the browser report of the run to FILE (.html): 3D replay, plots,\n"
    "                 statecharts over time (see `itasc report`); with --log, of a .jsonl log\n"
    "  --stall-time S a task whose error has not decreased for S seconds while the command was\n"
    "                 limited (a joint at a position, velocity or acceleration limit) is stalled:\n"
    "                 e_stalled and e_<task>_stalled are raised, the summary names the task and\n"
    "                 the joint (default 2; 0: off)\n"
    "  --quiet        print only the final summary (stalls, errors of statechart actions, the\n"
    "                 last line)\n"
    "\n"
    "exit status: 0 completed (or --duration elapsed without a failure), 1 model errors,\n"
    "             2 usage or unreadable file, 3 the run failed or did not complete, or the\n"
    "             log could not be written. A fault (NaN or inf measured or computed, a\n"
    "             solver or statechart action failing) stops the robot: the zero command\n"
    "             is sent and logged, e_emergency raised, the fault printed (status 3)\n";

constexpr int kRunFailed = 3;
constexpr double kDefaultLimit = 600.0;
constexpr double kMaxDuration = 86400.0;               // s: a day of control
constexpr double kMinPeriod = 1e-6, kMaxPeriod = 1.0;  // s
constexpr double kMaxCycles = 1e8;

bool parse_seconds(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && !s.empty() && std::isfinite(out) && out > 0.0;
}

// The per-cycle log: CSV or JSON lines, written through a buffer (the engine's cycle itself
// does not allocate; formatting is the logger's business).
class Logger {
 public:
  Logger(std::ostream& out, bool json, const runtime::Engine& e) : out_(out), json_(json) {
    if (json_) return;
    std::string h = "time";
    for (const std::string& n : e.joint_names()) h += ",q[" + n + "]";
    for (const std::string& n : e.joint_names()) h += ",qdot[" + n + "]";
    for (const std::string& n : e.joint_names()) h += ",qdot_measured[" + n + "]";
    for (const std::string& n : e.object_joint_names()) h += ",object[" + n + "]";
    // (comanip) The external wrench on each frame a controller yields to.
    for (const std::string& f : e.driver_context().wrench_frames) {
      for (const char* c : {"fx", "fy", "fz", "mx", "my", "mz"}) h += ",wrench[" + f + "]." + c;
    }
    for (std::size_t i = 0; i < e.task_count(); ++i) {
      const runtime::TaskView t = e.task(i);
      const std::string p(t.name);
      // Weight and priority as the statecharts may change them at run time.
      h += "," + p + ".enabled," + p + ".weight," + p + ".priority";
      for (const char* what : {"y", "y_d", "ydot_d", "error"}) {
        for (std::size_t k = 0; k < t.y.size(); ++k) {
          h += "," + p + "." + what + "[" + std::to_string(k + 1) + "]";
        }
      }
      for (std::size_t k = 0; k < t.force.size(); ++k) {
        h += "," + p + ".force[" + std::to_string(k + 1) + "]";
      }
      h += "," + p + ".position_error," + p + ".orientation_error";
      if (t.feature_space) h += "," + p + ".distance," + p + ".angle";
    }
    for (const std::string& c : e.chart_names()) h += ",state[" + c + "]";
    h += ",events,clamps\n";
    out_ << h;
  }

  // `measured`: the joint velocities the driver reported (qdot is the command).
  void write(const runtime::Engine& e, std::span<const double> measured, std::size_t clamps,
             std::size_t& event_cursor) {
    line_.clear();
    const auto& events = e.events();
    std::string evs;
    // Events dropped from the bounded log before this row are counted, not lost silently.
    if (event_cursor < events.dropped()) {
      evs = "(" + std::to_string(events.dropped() - event_cursor) + " events dropped)";
      event_cursor = events.dropped();
    }
    while (event_cursor < events.total()) {
      if (!evs.empty()) evs += ' ';
      evs += events.at_number(event_cursor++).name;
    }
    if (json_) {
      line_ += "{\"time\":";
      num(e.time());
      array("q", e.q());
      array("qdot", e.qdot());
      array("qdot_measured", measured);
      array("objects", e.object_q());
      if (!e.wrenches().empty()) {
        line_ += ",\"wrenches\":[";
        for (std::size_t k = 0; k < e.wrenches().size(); ++k) {
          if (k) line_ += ',';
          line_ += '[';
          for (int c = 0; c < 6; ++c) {
            if (c) line_ += ',';
            num(e.wrenches()[k][c]);
          }
          line_ += ']';
        }
        line_ += ']';
      }
      line_ += ",\"tasks\":{";
      for (std::size_t i = 0; i < e.task_count(); ++i) {
        const runtime::TaskView t = e.task(i);
        if (i) line_ += ',';
        line_ += '"' + json_escape(t.name) + "\":{\"enabled\":";
        line_ += t.enabled ? "true" : "false";
        line_ += ",\"weight\":";
        num(t.weight);
        line_ += ",\"priority\":" + std::to_string(t.priority);
        array("y", t.y);
        array("y_d", t.y_d);
        array("ydot_d", t.ydot_d);
        array("error", t.error);
        if (!t.force.empty()) array("force", t.force);
        line_ += ",\"position_error\":";
        num(t.position_error);
        line_ += ",\"orientation_error\":";
        num(t.orientation_error);
        if (t.feature_space) {
          line_ += ",\"distance\":";
          num(t.distance);
          line_ += ",\"angle\":";
          num(t.angle);
        }
        line_ += '}';
      }
      line_ += "},\"states\":[";
      const auto states = e.active_states();
      for (std::size_t i = 0; i < states.size(); ++i) {
        if (i) line_ += ',';
        line_ += '"' + json_escape(states[i]) + '"';
      }
      line_ += ']';
      // The transitions taken since the last record, with where each is written (the report
      // shows it on hover).
      const auto& trs = e.transitions();
      if (transition_cursor_ < trs.dropped()) transition_cursor_ = trs.dropped();
      if (transition_cursor_ < trs.total()) {
        line_ += ",\"entered\":[";
        for (bool first = true; transition_cursor_ < trs.total(); first = false) {
          const runtime::TransitionRecord& tr = trs.at_number(transition_cursor_++);
          if (!first) line_ += ',';
          line_ += "{\"chart\":\"" + json_escape(tr.chart) + "\",\"from\":\"" +
                   json_escape(tr.from) + "\",\"to\":\"" + json_escape(tr.to) +
                   "\",\"where\":\"" + json_escape(tr.where) + "\"}";
        }
        line_ += ']';
      }
      line_ += ",\"events\":\"" + json_escape(evs) + "\",\"clamps\":";
      line_ += std::to_string(clamps);
      // The solver's residual per priority level, for the report's plot.
      line_ += ",\"solver\":{\"residual\":[";
      const auto& levels = e.solver().report().levels;
      for (std::size_t l = 0; l < levels.size(); ++l) {
        if (l) line_ += ',';
        num(levels[l].residual_norm);
      }
      line_ += "],\"status\":[";
      for (std::size_t l = 0; l < levels.size(); ++l) {
        if (l) line_ += ',';
        line_ += '"';
        line_ += solver::to_string(levels[l].code);
        line_ += '"';
      }
      line_ += "]}}\n";
    } else {
      num(e.time());
      list(e.q());
      list(e.qdot());
      list(measured);
      list(e.object_q());
      for (const runtime::Wrench& w : e.wrenches()) list(std::span<const double>(w.data(), 6));
      for (std::size_t i = 0; i < e.task_count(); ++i) {
        const runtime::TaskView t = e.task(i);
        line_ += t.enabled ? ",1," : ",0,";
        num(t.weight);
        line_ += ',' + std::to_string(t.priority);
        list(t.y);
        list(t.y_d);
        list(t.ydot_d);
        list(t.error);
        list(t.force);
        line_ += ',';
        num(t.position_error);
        line_ += ',';
        num(t.orientation_error);
        if (t.feature_space) {
          line_ += ',';
          num(t.distance);
          line_ += ',';
          num(t.angle);
        }
      }
      for (const std::string& s : e.active_states()) {
        line_ += ',';
        line_ += s.substr(s.find(": ") + 2);
      }
      line_ += ',' + evs + ',' + std::to_string(clamps) + '\n';
    }
    out_ << line_;
  }

 private:
  void num(double v) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
    line_.append(buf, static_cast<std::size_t>(n));
  }
  void list(std::span<const double> v) {
    for (double x : v) {
      line_ += ',';
      num(x);
    }
  }
  void array(const char* key, std::span<const double> v) {
    line_ += ",\"";
    line_ += key;
    line_ += "\":[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) line_ += ',';
      num(v[i]);
    }
    line_ += ']';
  }
  std::ostream& out_;
  bool json_;
  std::string line_;
  std::size_t transition_cursor_ = 0;
};

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// What the log's header records of this run (the report's scene, limits and tasks).
report::RunDescription describe_run(const model::Model& m, const runtime::Engine& e) {
  report::RunDescription d;
  d.name = m.application.name;
  d.file = m.file;
  d.period = e.period();
  const runtime::DriverContext& ctx = e.driver_context();
  d.joint_names.assign(e.joint_names().begin(), e.joint_names().end());
  d.lower.assign(e.lower_limits().begin(), e.lower_limits().end());
  d.upper.assign(e.upper_limits().begin(), e.upper_limits().end());
  d.velocity.assign(d.joint_names.size(), 0.0);
  for (const runtime::SceneEntity& s : ctx.entities) {
    if (!s.robot) continue;
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
      const std::size_t k = static_cast<std::size_t>(s.offset) + j;
      if (k < d.velocity.size()) d.velocity[k] = s.joints[j].velocity_limit;
    }
  }
  d.object_joint_names.assign(e.object_joint_names().begin(), e.object_joint_names().end());
  d.scene = ctx.entities;
  for (const model::Task& t : m.tasks) {
    report::RunDescription::Task rt;
    rt.name = t.name;
    rt.feature = t.vkc.has_value();
    const model::TaskSetting& ts = m.task_settings[t.setting];
    rt.priority = ts.priority;
    if (ts.o1 && ts.o2) {
      rt.o1_entity = ts.o1->entity.name;
      rt.o1_frame = ts.o1->frame;
      rt.o2_entity = ts.o2->entity.name;
      rt.o2_frame = ts.o2->frame;
    }
    d.tasks.push_back(rt);
  }
  return d;
}

int run_run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string file, log_file, report_file;
  double duration = 0.0, period = 0.0, stall_time = runtime::kDefaultStallTime;
  bool realtime = false, quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto seconds = [&](double& v, const char* opt) {
      if (i + 1 >= args.size() || !parse_seconds(args[i + 1], v)) {
        err << "itasc run: " << opt << " takes a positive number of seconds\n" << kUsageText;
        return false;
      }
      ++i;
      return true;
    };
    if (a == "--duration") {
      if (!seconds(duration, "--duration")) return kUsage;
    } else if (a == "--period") {
      if (!seconds(period, "--period")) return kUsage;
    } else if (a == "--stall-time") {
      if (i + 1 < args.size() && args[i + 1] == "0") {
        stall_time = 0.0;
        ++i;
      } else if (!seconds(stall_time, "--stall-time")) {
        return kUsage;
      }
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--log") {
      if (i + 1 >= args.size()) {
        err << "itasc run: --log takes a file name ending in .csv or .jsonl\n" << kUsageText;
        return kUsage;
      }
      log_file = args[++i];
      const bool csv = log_file.size() > 4 && log_file.ends_with(".csv");
      const bool jsonl = log_file.size() > 6 && log_file.ends_with(".jsonl");
      if (!csv && !jsonl) {
        err << "itasc run: --log " << log_file << ": the name must end in .csv or .jsonl\n";
        return kUsage;
      }
    } else if (a == "--report") {
      if (i + 1 >= args.size() || !args[i + 1].ends_with(".html")) {
        err << "itasc run: --report takes a file name ending in .html\n" << kUsageText;
        return kUsage;
      }
      report_file = args[++i];
    } else if (!a.empty() && a[0] == '-') {
      err << "itasc run: unknown option '" << a << "'\n" << kUsageText;
      return kUsage;
    } else if (file.empty()) {
      file = a;
    } else {
      err << "itasc run: one model file at a time (got '" << file << "' and '" << a << "')\n";
      return kUsage;
    }
  }
  if (file.empty()) {
    err << kUsageText;
    return kUsage;
  }
  // The report is made from a JSON-lines log: the one asked for, or one beside the report.
  bool remove_log = false;
  if (!report_file.empty()) {
    if (log_file.ends_with(".csv")) {
      err << "itasc run: --report is made from a .jsonl log; --log " << log_file
          << " is CSV (give a .jsonl name, or no --log)\n";
      return kUsage;
    }
    if (log_file.empty()) {
      log_file = report_file + ".jsonl";
      remove_log = true;
    }
  }
  if (duration > kMaxDuration) {
    err << "itasc run: --duration " << duration << " is too long: at most " << kMaxDuration
        << " s (a day)\n";
    return kUsage;
  }
  if (period != 0.0 && (period < kMinPeriod || period > kMaxPeriod)) {
    err << "itasc run: --period " << period << " is out of range: a control period is between "
        << kMinPeriod << " and " << kMaxPeriod << " s\n";
    return kUsage;
  }
  if (!read_file(file)) {
    err << "itasc run: cannot read model file " << file << '\n';
    return kUsage;
  }

  // Verify: the model, then deployment (every property, size and frame). Refuse on errors.
  Diagnostics diags;
  CheckOptions lo;
  lo.deployment_checks = false;  // deploy() below makes them, with the same messages
  std::optional<model::Model> m = load(file, lo, diags);
  std::unique_ptr<runtime::Engine> engine;
  if (m && !diags.has_errors()) {
    runtime::DeployOptions dopt;
    dopt.period = period;
    dopt.stall_time = stall_time;
    engine = runtime::Engine::deploy(*m, dopt, diags);
  }
  if (!engine || diags.has_errors()) {
    render_text(err, diags);
    err << terminal_escape(file) << ": " << diags.count(Severity::Error)
        << (diags.count(Severity::Error) == 1 ? " error" : " errors") << "; not running it\n";
    return kModelErrors;
  }
  if (!quiet && !diags.empty()) render_text(out, diags);

  const double limit = duration > 0.0 ? duration : kDefaultLimit;
  if (limit / engine->period() > kMaxCycles) {
    err << "itasc run: " << fixed(limit, 3) << " s at a period of " << engine->period()
        << " s would be more than " << kMaxCycles << " cycles: shorten --duration or lengthen "
        << "--period\n";
    return kUsage;
  }

  // The robot: the driver the model names.
  std::unique_ptr<runtime::Driver> driver = runtime::make_driver(*engine, diags);
  runtime::Measured measured = engine->make_measured();
  runtime::Command command = engine->make_command();
  if (!driver || !driver->open(measured, diags)) {
    render_text(err, diags);
    err << file << ": the driver " << engine->driver_context().name << " could not be opened\n";
    return kRunFailed;
  }
  engine->connect(driver.get());
  const std::string driver_type(engine->driver_type());

  std::ofstream log;
  std::unique_ptr<Logger> logger;
  if (!log_file.empty()) {
    log.open(log_file);
    if (!log) {
      err << "itasc run: cannot write log file " << log_file << ": " << std::strerror(errno)
          << '\n';
      driver->close();
      return kUsage;
    }
    logger = std::make_unique<Logger>(log, log_file.ends_with(".jsonl"), *engine);
    if (log_file.ends_with(".jsonl")) log << report::log_header(describe_run(*m, *engine), diags) << '\n';
  }

  if (!quiet) {
    out << "itasc run: " << terminal_escape(file) << " (" << terminal_escape(m->application.name)
        << "), period " << fixed(engine->period() * 1e3, 3) << " ms, driver " << driver_type
        << (realtime ? ", real time" : "") << '\n';
    engine->on_transition([&out](const runtime::TransitionRecord& r) {
      // State and chart names are the model's text: escaped for the terminal.
      out << "[" << fixed(r.time, 3) << " s] " << terminal_escape(r.chart) << ": "
          << (r.from.empty() ? std::string("(start)") : terminal_escape(r.from)) << " -> "
          << terminal_escape(r.to) << '\n';
    });
  }

  // The loop: read -> update -> write, until the application ends, fails, or time is up.
  const auto wall0 = std::chrono::steady_clock::now();
  runtime::Status r = engine->start(measured);
  std::size_t event_cursor = 0;
  const long long cycles_max = std::llround(limit / engine->period());
  struct Tracking {
    double sumsq = 0.0, max = 0.0;
  };
  std::vector<Tracking> tracking(command.qdot.size());
  long long cycles = 0;
  std::string log_error;
  auto log_row = [&] {
    if (!logger || !log_error.empty()) return;
    logger->write(*engine, measured.qdot, driver->limit_clamps(), event_cursor);
    if (!log) log_error = std::strerror(errno);
  };
  // The safe stop: the zero command update() left (or make_command()'s) goes to the robot, so
  // that it does not keep moving with the last one; the row is logged.
  const std::string driver_source = "driver '" + engine->driver_context().name + "'";
  auto stop_robot = [&] {
    std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
    const runtime::Status w = driver->write(command, engine->driver_view());
    if (!w.ok()) {
      err << "itasc run: the zero command could not be sent to " << driver_source << ": "
          << w.reason << '\n';
    }
    log_row();
  };
  if (r.failed()) {
    stop_robot();
  } else {
    log_row();
  }
  auto next = std::chrono::steady_clock::now();
  const auto dt = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(engine->period()));
  while (r.code == runtime::StatusCode::Working && cycles < cycles_max && log_error.empty()) {
    r = driver->read(measured);
    // Velocity tracking: what the robot did against what the last command asked.
    for (std::size_t i = 0; i < tracking.size(); ++i) {
      const double e = std::abs(measured.qdot[i] - command.qdot[i]);
      tracking[i].sumsq += e * e;
      tracking[i].max = std::max(tracking[i].max, e);
    }
    if (!r.ok()) {
      r = engine->halt(driver_source + " could not read the robot", r);
      stop_robot();
      break;
    }
    r = engine->update(measured, command);
    ++cycles;
    if (r.failed()) {  // a fault (latched: the command is zero) or the emergency state
      stop_robot();
      break;
    }
    const runtime::Status w = driver->write(command, engine->driver_view());
    if (!w.ok()) {
      r = engine->halt(driver_source + " could not send the command", w);
      stop_robot();
      break;
    }
    log_row();
    if (realtime) {
      next += dt;
      std::this_thread::sleep_until(next);
    }
  }
  driver->close();
  if (logger && log_error.empty()) {
    log.flush();
    if (!log) log_error = std::strerror(errno);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  // Failed statechart actions are errors: printed even in quiet mode (to stderr there).
  for (const Diagnostic& d : engine->runtime_diagnostics().items()) {
    (quiet ? err : out) << format_line(d) << '\n';
  }
  if (!quiet) {
    out << "task errors at t = " << fixed(engine->time(), 3) << " s:\n";
    for (std::size_t i = 0; i < engine->task_count(); ++i) {
      const runtime::TaskView t = engine->task(i);
      std::string line = "  " + std::string(t.name);
      line.resize(std::max<std::size_t>(line.size() + 1, 24), ' ');
      if (t.feature_space) {
        line += "position " + fixed(t.position_error, 5) + " m, orientation " +
                fixed(t.orientation_error, 5) + " rad";
      } else {
        line += "largest joint error " + fixed(t.position_error, 5);
      }
      if (!t.enabled) line += " (disabled)";
      out << line << '\n';
    }
    for (std::size_t i = 0; i < engine->object_joint_names().size(); ++i) {
      out << "  " << engine->object_joint_names()[i] << " = " << fixed(engine->object_q()[i], 4)
          << '\n';
    }
    // A driver that measures the robot (physics, hardware) shows how far it followed the
    // commands; the kinematic simulation follows them exactly and prints nothing here.
    double worst = 0.0;
    for (const Tracking& t : tracking) worst = std::max(worst, t.max);
    if (worst > 0.0 && cycles > 0) {
      out << "velocity tracking (measured - commanded), rms / largest:\n";
      for (std::size_t i = 0; i < tracking.size(); ++i) {
        std::string line = "  " + engine->joint_names()[i];
        line.resize(std::max<std::size_t>(line.size() + 1, 30), ' ');
        out << line << fixed(std::sqrt(tracking[i].sumsq / static_cast<double>(cycles)), 5)
            << " / " << fixed(tracking[i].max, 5) << '\n';
      }
    }
    if (driver->limit_clamps() > 0) {
      out << "  the driver clamped a joint at its limits " << driver->limit_clamps() << " times\n";
    }
  }
  // Stalls are part of the summary (also when quiet): which task, since when, which joint.
  for (std::size_t i = 0; i < engine->task_count(); ++i) {
    const runtime::TaskView t = engine->task(i);
    if (!t.stall.happened()) continue;
    out << "stalled: task '" << terminal_escape(t.name)
        << "' made no progress from t = " << fixed(t.stall.since, 3) << " s to "
        << fixed(t.stall.time, 3) << " s (error " << fixed(t.stall.error, 5) << ") while joint '"
        << terminal_escape(t.stall.joint) << "' was " << runtime::stall_limit_name(t.stall.limit)
        << "; e_stalled raised"
        << (t.stalled ? ", still stalled at the end" : ", progressed again later") << '\n';
  }
  const std::string timing = std::to_string(cycles) + " cycles, " +
                             fixed(engine->time(), 3) + " s simulated in " + fixed(wall, 3) +
                             " s";
  if (!log_error.empty()) {
    err << "itasc run: writing log file " << log_file << " failed: " << log_error << " (" << timing
        << ")\n";
    return kRunFailed;
  }
  // The last line, and the exit status.
  std::string summary;
  int rc = kRunFailed;
  bool duration_elapsed = false;
  const runtime::Fault& fault = engine->fault();
  if (fault.active()) {
    // One line naming the source, the time and the safe state the run ended in.
    // The message holds the model's names (tasks, charts, their diagnostics): escaped.
    summary = "fault at t = " + fixed(fault.time, 3) + " s: " + terminal_escape(fault.message) +
              "; zero joint velocities sent, e_emergency raised" +
              (engine->final_state().empty()
                   ? std::string()
                   : " (application in " + std::string(engine->final_state()) + ")") +
              " (" + timing + ")";
  } else if (r.failed() && r.code != runtime::StatusCode::Emergency) {
    summary = "failed at t = " + fixed(engine->time(), 3) + " s: " +
              std::string(runtime::status_name(r.code)) + ": " + r.reason + " (" + timing + ")";
  } else if (engine->completed()) {
    summary = "completed: " + m->application.name + " reached its final state " +
              std::string(engine->final_state()) + " at t = " + fixed(engine->time(), 3) + " s (" +
              timing + ")";
    rc = kOk;
  } else if (engine->finished()) {
    summary = "not completed: " + m->application.name + " ended in " +
              std::string(engine->final_state()) + " at t = " + fixed(engine->time(), 3) + " s (" +
              timing + ")";
  } else if (duration > 0.0) {
    summary = "stopped after --duration " + fixed(duration, 3) + " s; final state not reached" +
              (engine->final_state().empty() ? std::string()
                                             : " (in " + std::string(engine->final_state()) + ")") +
              " (" + timing + ")";
    rc = kOk;
    duration_elapsed = true;
  } else {
    summary = "not completed: no final state within " + fixed(limit, 0) + " s (" + timing + ")";
  }
  out << summary << '\n';
  if (logger && log_file.ends_with(".jsonl")) {
    report::Outcome o;
    o.completed = engine->completed();
    o.duration_elapsed = duration_elapsed;
    o.final_state = std::string(engine->final_state());
    o.time = engine->time();
    o.cycles = static_cast<std::size_t>(cycles);
    o.summary = summary;
    log << report::log_outcome(o) << '\n';
    log.close();
    if (!log) {
      err << "itasc run: writing log file " << log_file << " failed: " << std::strerror(errno) << '\n';
      return kRunFailed;
    }
  }
  if (!report_file.empty()) {
    Diagnostics rd;
    const bool written = report::write_report(log_file, report_file, {}, rd);
    render_text(err, rd);
    if (remove_log) std::remove(log_file.c_str());
    if (!written) return kRunFailed;
    if (!quiet) out << "report: " << report_file << '\n';
  }
  return rc;
}

const CommandRegistrar reg{
    {"run", "verify, deploy and execute a model with its driver", kUsageText, run_run}};

}  // namespace
}  // namespace itasc::cli
