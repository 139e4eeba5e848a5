// The functions statecharts call (itasc.enable_task("pull"), itasc.set_goal("gen", 0.1, 0.2), ...):
// one table of name, arguments and the engine call, registered by one loop; and the loading of
// the model's charts (application, iTaSC, one per task).
#include <array>
#include <climits>
#include <cmath>

#include "engine_impl.hpp"
#include "itasc/dsl/value.hpp"

namespace itasc::runtime {

namespace {

// What an itasc.* function works on.
struct Target {
  const Deployment& dep;
  Data& data;
};

// What a function takes after its name argument (every function but itasc.time takes a name).
enum class Takes : std::uint8_t {
  Nothing,         // itasc.time()
  Name,            // itasc.enable_task(task)
  NameAndNumber,   // itasc.set_weight(task, weight)
  NameAndNumbers,  // itasc.set_goal(generator, v1, v2, ...)
};

struct Arguments {
  const std::string_view* name = nullptr;  // a view of the Lua string, for the call only
  std::span<const double> numbers;
};

struct ApiFunction {
  const char* name;       // the Lua name
  const char* signature;  // for the message when called wrongly
  Takes takes;
  fsm::HostReply (*call)(const Target& E, const Arguments& a);
};

fsm::HostReply reply(const Outcome& r) {
  return r.ok() ? fsm::HostReply::ok() : fsm::HostReply::fail(r.message);
}

constexpr std::array kApi{
    ApiFunction{"itasc.enable_task", "itasc.enable_task(task)", Takes::Name,
                [](const Target& E, const Arguments& a) {
                  return reply(set_task_enabled(E.dep, E.data, *a.name, true));
                }},
    ApiFunction{"itasc.disable_task", "itasc.disable_task(task)", Takes::Name,
                [](const Target& E, const Arguments& a) {
                  return reply(set_task_enabled(E.dep, E.data, *a.name, false));
                }},
    ApiFunction{"itasc.set_weight", "itasc.set_weight(task, weight)", Takes::NameAndNumber,
                [](const Target& E, const Arguments& a) {
                  return reply(set_task_weight(E.dep, E.data, *a.name, a.numbers[0]));
                }},
    ApiFunction{"itasc.set_priority", "itasc.set_priority(task, priority)", Takes::NameAndNumber,
                [](const Target& E, const Arguments& a) {
                  const double p = a.numbers[0];
                  // A priority that is no int (1e300, 2.5, nan) is no level: say so with the
                  // number as written, never cast it (a cast would print 1e300 as -2147483648).
                  if (!(p >= INT_MIN && p <= INT_MAX) || std::floor(p) != p) {
                    return fsm::HostReply::fail(
                        "priority " + dsl::format_number(p, false) +
                        " is not a level of this model (levels: " + E.dep.level_list() + ")");
                  }
                  return reply(set_task_priority(E.dep, E.data, *a.name, static_cast<int>(p)));
                }},
    ApiFunction{"itasc.start_generator", "itasc.start_generator(name)", Takes::Name,
                [](const Target& E, const Arguments& a) {
                  return reply(start_generator(E.dep, E.data, *a.name));
                }},
    ApiFunction{"itasc.stop_generator", "itasc.stop_generator(name)", Takes::Name,
                [](const Target& E, const Arguments& a) {
                  return reply(stop_generator(E.dep, E.data, *a.name));
                }},
    ApiFunction{"itasc.set_goal", "itasc.set_goal(name, v1, v2, ...)", Takes::NameAndNumbers,
                [](const Target& E, const Arguments& a) {
                  return reply(set_generator_goal(E.dep, E.data, *a.name, a.numbers));
                }},
    ApiFunction{"itasc.time", "itasc.time()", Takes::Nothing,
                [](const Target& E, const Arguments&) { return fsm::HostReply::ok(E.data.time); }},
    ApiFunction{"itasc.task_error", "itasc.task_error(task)", Takes::Name,
                [](const Target& E, const Arguments& a) {
                  const int ti = E.dep.find_task(*a.name);
                  if (ti < 0) {
                    return fsm::HostReply::fail(unknown("task", *a.name, E.dep.task_names()));
                  }
                  return fsm::HostReply::ok(E.data.tasks[ti].pos_err);
                }},
};

// The arguments of `c` as `f` takes them, or the message saying how to call it.
fsm::HostReply call(const Target& E, const ApiFunction& f, const fsm::HostCall& c) {
  Arguments a;
  if (f.takes != Takes::Nothing) {
    a.name = c.args.empty() ? nullptr : std::get_if<std::string_view>(&c.args[0]);
    if (!a.name) return fsm::HostReply::fail(std::string(f.signature) + ": a name expected first");
  }
  // Numbers after the name, gathered in the engine's scratch (reserved; grows only for goals
  // longer than any task's outputs).
  std::vector<double>& numbers = E.data.call_numbers;
  numbers.clear();
  for (std::size_t i = 1; i < c.args.size(); ++i) {
    const double* v = std::get_if<double>(&c.args[i]);
    if (!v)
      return fsm::HostReply::fail(std::string(f.signature) + ": argument " + std::to_string(i + 1) +
                                  " must be a number");
    numbers.push_back(*v);
  }
  if (f.takes == Takes::NameAndNumber && numbers.size() != 1) {
    return fsm::HostReply::fail(std::string(f.signature) + ": expects a name and one number");
  }
  a.numbers = numbers;
  return f.call(E, a);
}

}  // namespace

void install_chart_api(const Deployment& dep, Data& data) {
  data.host = std::make_unique<fsm::FsmHost>(dep.model->base_dir);
  const Deployment* dp = &dep;
  Data* ip = &data;
  for (const ApiFunction& f : kApi) {
    data.host->register_function(f.name, [dp, ip, &f](const fsm::HostCall& c) {
      return call({*dp, *ip}, f, c);
    });
  }
  data.bus.install(*data.host);
  // itasc.raise also reaches the driver: wrap the bus's function.
  data.host->register_function("itasc.raise", [ip](const fsm::HostCall& c) {
    const std::string_view* ev =
        c.args.empty() ? nullptr : std::get_if<std::string_view>(&c.args[0]);
    if (!ev) return fsm::HostReply::fail("itasc.raise(event [, target]): event name expected");
    const std::string_view* target =
        c.args.size() > 1 ? std::get_if<std::string_view>(&c.args[1]) : nullptr;
    if (ip->bus.raise(*ev, target ? *target : std::string_view("all"), c.chart) ==
        fsm::RaiseStatus::UnknownTarget) {
      std::string known;
      for (const std::string& n : ip->bus.target_names()) known += (known.empty() ? "" : ", ") + n;
      return fsm::HostReply::fail("itasc.raise: unknown target '" + std::string(*target) +
                                  "' (known: " + known + ")");
    }
    const int id = ip->intern(*ev);
    ip->log_event(id);
    ip->to_driver(id);  // its answers (e_grasped) are queued for after this step
    return fsm::HostReply::ok();
  });
  const std::vector<std::string> names(data.event_names.begin(), data.event_names.end());
  data.host->declare_events(names);
}

void load_charts(Data& E, const model::Model& m, Diagnostics& diags) {
  // Every event any chart names, the engine raises or the driver raises is known to every chart
  // from the start: a chart meeting a name for the first time while running would intern it,
  // which allocates. A first pass reads the names the charts use.
  std::vector<const model::FsmRef*> refs;
  if (m.application.fsm) refs.push_back(&*m.application.fsm);
  if (m.itasc.fsm) refs.push_back(&*m.itasc.fsm);
  for (const model::Task& t : m.tasks) {
    if (t.fsm) refs.push_back(&*t.fsm);
  }
  {
    fsm::ChartLoadOptions first;
    first.external_events.assign(E.event_names.begin(), E.event_names.end());
    Diagnostics ignored;  // the second pass reports
    for (const model::FsmRef* ref : refs) {
      std::unique_ptr<fsm::Chart> chart = E.host->load(ref->file, ignored, first);
      if (!chart) continue;
      for (const std::string& name : chart->model().events) {
        if (name.find('@') == std::string::npos) (void)E.intern(name);  // not e_done@<state>
      }
      for (const std::string& name : chart->model().raised_events) (void)E.intern(name);
    }
    const std::vector<std::string> names(E.event_names.begin(), E.event_names.end());
    E.host->declare_events(names);
  }
  fsm::ChartLoadOptions lo;
  lo.external_events.assign(E.event_names.begin(), E.event_names.end());
  auto load = [&](const std::optional<model::FsmRef>& ref, fsm::ChartLevel level,
                  std::string name) {
    if (!ref) return;
    std::unique_ptr<fsm::Chart> chart = E.host->load(ref->file, diags, lo);
    if (!chart) return;
    // Every event the engine may broadcast is known to the chart before it steps, so that
    // delivering one allocates nothing (a chart learning a name while stepping would).
    chart->know_events(lo.external_events);
    chart->add_observer(&E.observer);
    E.bus.attach(*chart, level, name);
    std::vector<std::string> where;
    where.reserve(chart->model().transitions.size());
    for (const fsm::Transition& t : chart->model().transitions) {
      where.push_back(t.where.known() ? t.where.file + ":" + std::to_string(t.where.line) : "");
    }
    E.charts.push_back({std::move(name), std::move(chart), {}, std::move(where), -1});
  };
  E.charts.reserve(2 + m.tasks.size());  // the transition log keeps views of the names
  load(m.application.fsm, fsm::ChartLevel::Application, "application");
  if (m.application.fsm && !E.charts.empty()) E.app_chart = 0;
  load(m.itasc.fsm, fsm::ChartLevel::Itasc, "itasc");
  for (const model::Task& t : m.tasks) load(t.fsm, fsm::ChartLevel::Task, t.name);
  E.resolve_lifecycle();
}

}  // namespace itasc::runtime
