// `itasc fsm FILE [--events e1,e2,...] [--dot]`: load an rFSM file, check it, and show what it
// does: each step's events, exits, entries, raised events and active configuration.
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "itasc/core/source.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::cli {
namespace {

using namespace itasc::fsm;

class Printer : public ChartObserver {
 public:
  explicit Printer(std::ostream& out) : out_(out) {}
  void on_step(const Chart& c, std::span<const EventId> events) override {
    flush(c);
    out_ << "step " << ++steps_ << "  events:";
    for (EventId e : events) out_ << ' ' << c.model().event_name(e);
    out_ << '\n';
    dirty_ = true;
  }
  void on_enter(const Chart& c, NodeId s) override { line("enter " + c.model().nodes[s].fqn); }
  void on_exit(const Chart& c, NodeId s) override { line("exit  " + c.model().nodes[s].fqn); }
  void on_transition(const Chart& c, TransitionId t) override {
    const Transition& tr = c.model().transitions[t];
    line("trans " + c.model().transition_label(t) + "  (" + tr.where.file + ":" +
         std::to_string(tr.where.line) + ")");
  }
  void on_raise(const Chart& c, EventId e) override {
    if (dirty_) line("raise " + c.model().event_name(e));
  }
  void on_no_transition(const Chart&, std::span<const EventId>) override {
    line("no enabled transition");
  }
  void on_doo(const Chart& c, NodeId s, DooResult r) override {
    if (!dirty_) {
      out_ << "step " << ++steps_ << "  (no events)\n";
      dirty_ = true;
    }
    static const char* const names[] = {"yielded", "yielded idle", "finished", "failed"};
    line("doo   " + c.model().nodes[s].fqn + " " + names[static_cast<int>(r)]);
  }
  void flush(const Chart& c) {
    if (!dirty_) return;
    std::string act;
    for (const std::string& f : c.active_fqns()) act += (act.empty() ? "" : " > ") + f;
    line("active: " + act);
    dirty_ = false;
  }
  void line(const std::string& s) { out_ << "    " << s << '\n'; }

 private:
  std::ostream& out_;
  int steps_ = 0;
  bool dirty_ = false;
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int run_fsm(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string file;
  std::vector<std::string> events;
  bool dot = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--dot") {
      dot = true;
    } else if (args[i] == "--events" && i + 1 < args.size()) {
      events = split_commas(args[++i]);
    } else if (args[i].rfind("--events=", 0) == 0) {
      events = split_commas(args[i].substr(9));
    } else if (!args[i].empty() && args[i][0] == '-') {
      err << "itasc fsm: unknown option '" << args[i] << "'\n";
      return kUsage;
    } else if (file.empty()) {
      file = args[i];
    } else {
      err << "itasc fsm: one FSM file at a time\n";
      return kUsage;
    }
  }
  if (file.empty()) {
    err << "usage: itasc fsm FILE [--events e1,e2,...] [--dot]\n";
    return kUsage;
  }
  if (!read_file(file)) {
    err << "itasc fsm: cannot read '" << file << "'\n";
    return kUsage;
  }
  FsmHost host(parent_dir(file).empty() ? "." : parent_dir(file));
  // The runtime's host functions, as stand-ins that show the call.
  // (A misspelled name stays unknown and fails, as it would in `itasc run`.)
  for (const char* name : {"itasc.enable_task", "itasc.disable_task", "itasc.set_weight",
                           "itasc.set_priority", "itasc.start_generator", "itasc.stop_generator",
                           "itasc.set_goal", "itasc.time", "itasc.task_error"}) {
    host.register_function(name, [&out, name](const HostCall& call) {
      std::string line = std::string("    host  ") + name + "(";
      for (std::size_t i = 0; i < call.args.size(); ++i) {
        if (i > 0) line += ", ";
        const HostArg& v = call.args[i];
        if (auto* s = std::get_if<std::string_view>(&v)) line += "\"" + std::string(*s) + "\"";
        if (auto* d = std::get_if<double>(&v)) {
          std::ostringstream n;
          n << *d;
          line += n.str();
        }
        if (auto* b = std::get_if<bool>(&v)) line += *b ? "true" : "false";
        if (std::holds_alternative<std::monostate>(v)) line += "nil";
      }
      out << line << ")\n";
      // The queries answer 0 here: no robot moves in this tool.
      const std::string_view n(name);
      return n == "itasc.time" || n == "itasc.task_error" ? HostReply::ok(0.0) : HostReply::ok();
    });
  }
  Chart* self = nullptr;
  host.register_function("itasc.raise", [&out, &self](const HostCall& call) {
    if (call.args.empty() || !std::holds_alternative<std::string_view>(call.args[0])) {
      return HostReply::fail("expects an event name (a string) as its first argument");
    }
    const std::string e(std::get<std::string_view>(call.args[0]));
    const std::string target =
        call.args.size() > 1 && std::holds_alternative<std::string_view>(call.args[1])
            ? std::string(std::get<std::string_view>(call.args[1]))
            : "";
    if (target.empty() || target == "self") {
      if (self != nullptr) self->send_event(e);
    } else {
      out << "    raise " << e << " -> " << target << " (another level: not loaded here)\n";
    }
    return HostReply::ok();
  });

  Diagnostics diags;
  ChartLoadOptions options;
  options.external_events = events;
  std::unique_ptr<Chart> chart = host.load(file, diags, options);
  render_text(err, diags);
  if (chart == nullptr) return kModelErrors;
  self = chart.get();
  if (dot) {
    out << to_dot(chart->model());
    return kOk;
  }
  Printer printer(out);
  chart->add_observer(&printer);
  int status = kOk;
  auto settle = [&]() {
    const StepResult r = chart->run();
    printer.flush(*chart);
    const Diagnostics d = chart->take_diagnostics();
    render_text(err, d);
    if (r.status == StepStatus::Idle) {
      out << "idle in " << chart->active_leaf_fqn() << '\n';
    } else {
      out << step_status_name(r.status) << " in " << chart->active_leaf_fqn() << '\n';
      status = kModelErrors;
    }
  };
  settle();
  for (const std::string& e : events) {
    out << "send " << e << '\n';
    chart->send_event(e);
    settle();
  }
  return status;
}

const CommandRegistrar reg{{"fsm", "run an rFSM statechart file on a list of events",
                            "usage: itasc fsm FILE [--events e1,e2,...] [--dot]\n\n"
                            "Loads and checks the statechart, runs it until idle, then sends each\n"
                            "event in turn and runs until idle again, printing every step: the\n"
                            "events it took, exits, transitions, entries, raised events and the\n"
                            "active configuration.\n\n"
                            "  --events e1,e2  events to send, in order (also declared as known)\n"
                            "  --dot           print the chart as Graphviz dot instead\n\n"
                            "Exit codes: 0 ok, 1 errors in the chart or a failed action, 2 usage.\n",
                            run_fsm}};

}  // namespace
}  // namespace itasc::cli
