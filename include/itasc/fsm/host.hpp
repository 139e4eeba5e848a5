// The host side of the statecharts: loading rFSM files into a sandbox, C++ functions callable
// from FSM actions (`itasc.enable_task("reach")`), the events the host itself raises, and the
// event bus over which the charts of the three levels (Application, iTaSC, Task) talk.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/sandbox.hpp"
#include "itasc/fsm/chart.hpp"

namespace itasc::fsm {

// A Lua value crossing into C++: nil, boolean, number or string (a host function's answer).
using HostValue = std::variant<std::monostate, bool, double, std::string>;

// An argument of a host function. A string views the Lua string on the caller's stack, valid for
// the call only (copy it to keep it): a call copies nothing, so the statecharts' calls into the
// engine allocate nothing in the control loop.
using HostArg = std::variant<std::monostate, bool, double, std::string_view>;

struct HostCall {
  std::string_view name;  // "itasc.enable_task"
  std::span<const HostArg> args;  // up to kInlineHostArgs without an allocation
  Chart* chart = nullptr;  // the chart whose action is calling (null while loading)
};

// What a host function answers: a value for Lua, or an error that becomes a Lua error (and so a
// diagnostic naming the action that called it).
struct HostReply {
  HostValue value;
  std::string error;
  static HostReply ok(HostValue v = {}) { return {std::move(v), {}}; }
  static HostReply fail(std::string message) { return {{}, std::move(message)}; }
};

using HostFunction = std::function<HostReply(const HostCall&)>;

// A call with more arguments than this gathers them on the heap (set_goal with a long vector).
inline constexpr int kInlineHostArgs = 32;

struct ChartLoadOptions {
  // Events the host (or another level) sends into this chart: the "never raised" check counts
  // them as raised, on top of FsmHost::declared_events().
  std::vector<std::string> external_events;
  bool warn_unraised_events = true;
};

class FsmHost {
 public:
  // Owns a sandbox rooted at `root_dir` (the model's folder), with the shipped FSM library
  // folder (data_dir()/fsm) as a second root.
  explicit FsmHost(std::string root_dir, dsl::SandboxLimits limits = {});
  // Uses someone else's sandbox (e.g. the model's); it must outlive the host.
  explicit FsmHost(dsl::Sandbox& sandbox);
  ~FsmHost();
  FsmHost(const FsmHost&) = delete;
  FsmHost& operator=(const FsmHost&) = delete;

  dsl::Sandbox& sandbox() { return *sandbox_; }

  // Makes `fn` callable from every chart as `lua_name` ("itasc.set_weight" creates the table
  // `itasc` when needed). Registering a name again replaces the function.
  void register_function(std::string_view lua_name, HostFunction fn);

  // Events the host raises into charts (e.g. "e_emergency" from a driver fault).
  void declare_event(std::string event);
  void declare_events(std::span<const std::string> events);
  const std::vector<std::string>& declared_events() const { return declared_; }

  // Loads an rFSM file (which returns its root state), resolves and checks it. Returns null when
  // there are errors; warnings are added to `diags` either way. The host must outlive the chart.
  std::unique_ptr<Chart> load(const std::string& path, Diagnostics& diags,
                              const ChartLoadOptions& options = {});

  // The chart whose action is running (for host functions and rfsm.send_events); null otherwise.
  Chart* current_chart() const { return current_; }

  struct Impl;

 private:
  friend class Chart;
  friend struct ChartAccess;
  void install_rfsm();
  std::unique_ptr<dsl::Sandbox> owned_;
  dsl::Sandbox* sandbox_ = nullptr;
  std::vector<std::string> declared_;
  std::vector<std::unique_ptr<HostFunction>> functions_;  // stable addresses for the closures
  Chart* current_ = nullptr;
};

// Loads `path` in a fresh host (root: the file's folder) and adds every problem to `diags`:
// unknown states, doo on composites, missing initial connectors, unreachable states, events
// nothing raises (warnings), conflicting transitions. Returns false when there are errors.
bool check_file(const std::string& path, Diagnostics& diags, const ChartLoadOptions& options = {});

// A statechart from text, loaded and stepped in one call (for fuzzing and tests): `text` is
// written to a private temporary folder as `chart.lua` (nothing else is there to include but the
// shipped FSM library),
// loaded in a fresh host with `limits` and an event bus (itasc.raise reaches the chart itself
// as "application"), started, and then each of `events` is sent and followed by one run().
// Every problem lands in `diags`; nothing throws, and the limits bound time and memory.
struct ChartTextResult {
  bool loaded = false;                   // the text loaded and passed the checks
  StepStatus status = StepStatus::Idle;  // the worst status of the runs
  int steps = 0;                         // steps taken over all runs
  std::vector<std::string> active;       // the active configuration at the end
};
ChartTextResult run_chart_text(std::string_view text, std::span<const std::string> events,
                               Diagnostics& diags, const dsl::SandboxLimits& limits = {}) noexcept;

// The levels of the paper whose statecharts talk by events.
enum class ChartLevel : std::uint8_t { Application, Itasc, Task };
std::string_view level_name(ChartLevel l);  // "application", "itasc", "task"

enum class [[nodiscard]] RaiseStatus : std::uint8_t { Delivered, UnknownTarget };

// The runtime owns one bus; each chart is attached under its level and a name (the task's name
// for Task charts). Targets: a chart's name, "application", "itasc", "tasks" (every Task chart),
// "all", or "self"/"" (the raising chart).
class EventBus {
 public:
  void attach(Chart& chart, ChartLevel level, std::string name);
  void detach(const Chart& chart);

  // Queues `event` in the target charts (for their next step). `from` is the raising chart
  // (used for "self"); null when the host raises.
  RaiseStatus raise(std::string_view event, std::string_view target, const Chart* from = nullptr);

  // Registers `itasc.raise(event [, target])` in the host's sandbox: actions raise events to
  // other levels. An unknown target is a Lua error listing the known ones.
  void install(FsmHost& host);

  // Enters every attached chart that has not started, Task charts first, so that no chart is
  // sent an event before it runs: rFSM's first step consumes all queued events while entering.
  StepStatus start_all();

  // Starts the charts, then runs every chart once (Application first, then iTaSC, then tasks)
  // and, while events are waiting, the charts that have them, at most `max_rounds` rounds; a
  // doo that yields idle thus runs once per call. Returns the worst status seen.
  StepStatus run_all(int max_rounds = 100);

  // Every delivered event, for traces: (event, target chart name).
  std::function<void(std::string_view event, std::string_view to)> on_deliver;

  std::vector<std::string> target_names() const;

 private:
  struct Member {
    Chart* chart;
    ChartLevel level;
    std::string name;
  };
  std::vector<Member> members_;
};

}  // namespace itasc::fsm
