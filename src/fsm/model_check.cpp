#include "itasc/fsm/model_check.hpp"

#include <algorithm>
#include <cstdio>

#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::fsm {

namespace {

std::string folder_of(const std::string& f) { return parent_dir(f).empty() ? "." : parent_dir(f); }

// Loads every file once in a host whose sandbox has all their folders as roots; `charts` gets
// the charts that loaded (null for those that did not), in the order of `files`. `host_events`:
// what the host raises besides (the engine's events for a model).
void load_all(const std::vector<std::string>& files, Diagnostics& diags,
              std::vector<std::unique_ptr<Chart>>* charts, std::unique_ptr<FsmHost>& host,
              const std::vector<std::string>& host_events = {}) {
  auto make_host = [&files]() {
    auto h = std::make_unique<FsmHost>(folder_of(files[0]));
    for (const std::string& f : files) h->sandbox().add_root(folder_of(f));
    return h;
  };
  // First: what every file raises (and declares as sent to it).
  ChartLoadOptions quiet;
  quiet.warn_unraised_events = false;
  std::vector<std::string> raised = host_events;
  {
    auto h = make_host();
    for (const std::string& f : files) {
      Diagnostics scratch;
      if (auto c = h->load(f, scratch, quiet)) {
        for (const auto* list : {&c->model().raised_events, &c->model().external_events}) {
          raised.insert(raised.end(), list->begin(), list->end());
        }
      }
    }
  }
  // Then the real check, with all of it known.
  ChartLoadOptions options;
  options.external_events = raised;
  host = make_host();
  for (const std::string& f : files) {
    std::unique_ptr<Chart> c = host->load(f, diags, options);
    if (charts != nullptr) charts->push_back(std::move(c));
  }
}

std::vector<std::string> unique_files(std::span<const std::string> paths) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    if (std::find(files.begin(), files.end(), p) == files.end()) files.push_back(p);
  }
  return files;
}

}  // namespace

void check_files(std::span<const std::string> paths, Diagnostics& diags) {
  const std::vector<std::string> files = unique_files(paths);
  if (files.empty()) return;
  std::unique_ptr<FsmHost> host;
  load_all(files, diags, nullptr, host);
}

namespace {

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The itasc.* calls whose first argument names a task or a generator, and what it names.
struct NamedCall {
  const char* function;
  bool generator;  // else a task
};
constexpr NamedCall kNamedCalls[] = {
    {"enable_task", false},   {"disable_task", false}, {"set_weight", false},
    {"set_priority", false},  {"task_error", false},   {"start_generator", true},
    {"stop_generator", true}, {"set_goal", true},
};

}  // namespace

std::span<const std::string_view> engine_chart_functions() noexcept {
  // src/runtime/chart_api.cpp registers these (and the event bus itasc.raise); a test runs a
  // chart that compares this list with the `itasc` table the engine gives the charts.
  static constexpr std::string_view kFunctions[] = {
      "enable_task",    "disable_task", "set_weight", "set_priority", "start_generator",
      "stop_generator", "set_goal",     "time",       "task_error",   "raise"};
  return kFunctions;
}

namespace {

// Every itasc.<function>(...) of the loaded charts checked against the engine's functions (a
// misspelled one is nil when the action runs), and a literal first argument against the model
// as the engine checks it at run time (Engine::Impl::unknown): unknown task or setpoint
// generator with did-you-mean, a literal priority that is no level of the model.
void check_host_calls(const std::vector<std::unique_ptr<Chart>>& loaded, const model::Model& m,
                      Diagnostics& diags) {
  std::vector<std::string> tasks, generators;
  for (const model::Task& t : m.tasks) tasks.push_back(t.name);
  for (const model::SetpointGenerator& g : m.setpoint_generators) generators.push_back(g.name);
  std::vector<int> levels;
  for (const model::TaskSetting& ts : m.task_settings) {
    if (std::find(levels.begin(), levels.end(), ts.priority) == levels.end()) {
      levels.push_back(ts.priority);
    }
  }
  std::sort(levels.begin(), levels.end());
  std::string level_text;
  for (int l : levels) level_text += (level_text.empty() ? "" : ", ") + std::to_string(l);
  std::vector<std::pair<std::string, int>> reported;  // a file two charts include: once
  for (const std::unique_ptr<Chart>& c : loaded) {
    if (c == nullptr) continue;
    const ChartModel& cm = c->model();
    for (const HostCallSite& call : cm.host_calls) {
      const std::span<const std::string_view> api = engine_chart_functions();
      if (std::find(api.begin(), api.end(), call.function) == api.end()) {
        const std::pair<std::string, int> key{call.where.file, call.where.line};
        if (std::find(reported.begin(), reported.end(), key) != reported.end()) continue;
        reported.push_back(key);
        const ActionSource* action = cm.action_at(call.where.file, call.where.line);
        std::vector<std::string> names;
        std::string list;
        for (std::string_view f : api) {
          names.push_back("itasc." + std::string(f));
          list += (list.empty() ? "" : ", ") + names.back();
        }
        std::string help = did_you_mean("itasc." + call.function, names);
        if (help.empty()) help = "the engine's functions: " + list;
        diags.error(action != nullptr ? action->path : "root",
                    "unknown function itasc." + call.function +
                        " (the action fails when it runs: the engine has no such function)",
                    call.where, std::move(help));
        continue;
      }
      if (!call.literal) continue;
      const NamedCall* named = nullptr;
      for (const NamedCall& n : kNamedCalls) {
        if (call.function == n.function) named = &n;
      }
      if (named == nullptr) continue;
      const std::pair<std::string, int> key{call.where.file, call.where.line};
      if (std::find(reported.begin(), reported.end(), key) != reported.end()) continue;
      const ActionSource* action = cm.action_at(call.where.file, call.where.line);
      const std::string path = action != nullptr ? action->path : "root";
      const std::vector<std::string>& known = named->generator ? generators : tasks;
      const char* what = named->generator ? "setpoint generator" : "task";
      if (std::find(known.begin(), known.end(), call.name) == known.end()) {
        reported.push_back(key);
        std::string help = did_you_mean(call.name, known);
        if (help.empty()) {
          std::string list;
          for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
          help = list.empty() ? std::string("the model has no ") + what
                              : std::string(what) + "s of the model: " + list;
        }
        diags.error(path,
                    "itasc." + call.function + ": unknown " + what + " '" + call.name +
                        "' (the action fails when it runs)",
                    call.where, std::move(help));
        continue;
      }
      if (call.function == "set_priority" && call.has_number &&
          std::find(levels.begin(), levels.end(), static_cast<int>(call.number)) == levels.end()) {
        reported.push_back(key);
        diags.error(path,
                    "itasc.set_priority('" + call.name + "', " + format_number(call.number) +
                        "): priority " + format_number(call.number) +
                        " is not a level of this model (levels: " + level_text + ")",
                    call.where, "use a priority some TaskSetting of the model has");
      }
    }
  }
}

// check_charts, and the host calls against the model when there is one.
void check_charts_of(std::span<const ChartFile> charts, const model::Model* model,
                     Diagnostics& diags);

}  // namespace

void check_charts(std::span<const ChartFile> charts, Diagnostics& diags) {
  check_charts_of(charts, nullptr, diags);
}

namespace {

void check_charts_of(std::span<const ChartFile> charts, const model::Model* model,
                     Diagnostics& diags) {
  std::vector<std::string> paths;
  for (const ChartFile& c : charts) paths.push_back(c.file);
  const std::vector<std::string> files = unique_files(paths);
  if (files.empty()) return;
  std::unique_ptr<FsmHost> host;
  std::vector<std::unique_ptr<Chart>> loaded;
  // The events the engine raises for this model are raised (not "never raised" warnings).
  std::vector<std::string> engine_events;
  if (model != nullptr) {
    engine_events = {"e_emergency", "e_stalled"};
    for (const model::Task& t : model->tasks) {
      engine_events.push_back("e_" + t.name + "_converged");
      engine_events.push_back("e_" + t.name + "_stalled");
    }
    for (const model::SetpointGenerator& g : model->setpoint_generators) {
      engine_events.push_back("e_" + g.name + "_finished");
    }
  }
  load_all(files, diags, &loaded, host, engine_events);

  // The targets the event bus resolves (EventBus::raise): the raising chart, groups, levels
  // with a chart, and the charts by name.
  std::vector<std::string> known{"self", "all", "tasks"};
  bool any_task = false;
  for (const ChartFile& c : charts) {
    const std::string level(level_name(c.level));
    if (c.level != ChartLevel::Task &&
        std::find(known.begin(), known.end(), level) == known.end()) {
      known.push_back(level);
    }
    any_task = any_task || c.level == ChartLevel::Task;
    if (std::find(known.begin(), known.end(), c.name) == known.end()) known.push_back(c.name);
  }
  if (any_task) known.emplace_back("task");
  std::string known_text;
  for (const std::string& k : known) known_text += (known_text.empty() ? "" : ", ") + k;

  std::vector<std::pair<std::string, int>> reported;  // a file two charts include: once
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (loaded[i] == nullptr) continue;
    const ChartModel& m = loaded[i]->model();
    for (const RaiseSite& site : m.raise_sites) {
      if (site.target.empty() ||
          std::find(known.begin(), known.end(), site.target) != known.end()) {
        continue;
      }
      const std::pair<std::string, int> key{site.where.file, site.where.line};
      if (std::find(reported.begin(), reported.end(), key) != reported.end()) continue;
      reported.push_back(key);
      const ActionSource* action = m.action_at(site.where.file, site.where.line);
      std::string why = "no chart of the model is called so";
      if (site.target == "application" || site.target == "itasc") {
        why = "the model has no statechart at the " + site.target + " level";
      }
      std::string help = did_you_mean(site.target, known);
      if (help.empty()) help = "targets: " + known_text;
      diags.error(action != nullptr ? action->path : "root",
                  "itasc.raise" +
                      (site.event.empty() ? std::string() : "('" + site.event + "', ...)") +
                      " to unknown target '" + site.target + "': " + why,
                  site.where, std::move(help));
    }
  }
  if (model != nullptr) check_host_calls(loaded, *model, diags);
}

}  // namespace

void check_model_fsms(const model::Model& m, Diagnostics& diags) {
  std::vector<ChartFile> charts;
  auto add = [&charts](const model::Level& l, ChartLevel level, const std::string& name) {
    if (l.fsm && !l.fsm->file.empty()) charts.push_back({l.fsm->file, level, name});
  };
  add(m.application, ChartLevel::Application, "application");
  add(m.itasc, ChartLevel::Itasc, "itasc");
  for (const model::Task& t : m.tasks) add(t, ChartLevel::Task, t.name);
  check_charts_of(charts, &m, diags);
}

model::VerificationPass verification_pass() { return {"fsm", check_model_fsms}; }

}  // namespace itasc::fsm
