// An rFSM-compatible statechart: the tree of states and connectors loaded from an rFSM-style Lua
// file (ChartModel, plain data a checker or a generator can walk) and its run-time state (Chart).
// Semantics as rFSM's: a step takes every queued event, searches the active
// configuration from the root down for an enabled transition (higher pn first), and executes one
// compound transition: exit up to the least common ancestor, effect, enter down.
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "itasc/core/diagnostic.hpp"

namespace itasc::fsm {

class FsmHost;
class Chart;

using NodeId = std::int32_t;
using TransitionId = std::int32_t;
using EventId = std::int32_t;
inline constexpr NodeId kNoNode = -1;
inline constexpr EventId kNoEvent = -1;

enum class NodeKind : std::uint8_t { State, Connector };

struct Node {
  std::string name;  // "hello"; the root is "root"
  std::string fqn;   // "root.hello"
  NodeKind kind = NodeKind::State;
  NodeId parent = kNoNode;
  std::vector<NodeId> children;   // states and connectors, in source order
  std::vector<TransitionId> out;  // outgoing transitions, higher pn first, then source order
  NodeId initial = kNoNode;       // a composite's `initial` connector
  SourceRegion where;
  int depth = 0;  // root: 0
  bool has_entry = false;
  bool has_exit = false;
  bool has_doo = false;
  bool implicit = false;          // a connector created because a transition referenced it
  EventId done_event = kNoEvent;  // leaf states: "e_done@<fqn>"

  bool is_state() const { return kind == NodeKind::State; }
  bool is_connector() const { return kind == NodeKind::Connector; }
  // rFSM's rule: a state with sub-nodes (states or connectors) is composite.
  bool is_composite() const { return is_state() && !children.empty(); }
  bool is_leaf() const { return is_state() && children.empty(); }
};

struct Transition {
  NodeId src = kNoNode;
  NodeId tgt = kNoNode;          // resolved; a composite target is replaced by its `initial`
  NodeId written_tgt = kNoNode;  // the node the file named (the composite itself)
  NodeId owner = kNoNode;        // the state whose table lists the transition
  std::string path;              // its place in the file: "root[3]" (array entry 3 of root)
  std::string src_text;          // as written: "hello", ".a.b", "root.a"
  std::string tgt_text;
  std::vector<EventId> events;  // empty: enabled in any step that has events (rFSM)
  int pn = 0;
  bool has_guard = false;
  bool has_effect = false;
  SourceRegion where;
};

// An action of the chart (entry, exit, doo, guard, effect) as the loader found it: its model path
// and where its function was written, so that a failure while stepping names a file and a line
// even when Lua's own message has none (an error object that is a table, a limit).
struct ActionSource {
  std::string path;    // "root.hello.entry", "root[2].guard"
  SourceRegion where;  // the function's first line (the state's line when it is no file's)
  int last_line = 0;   // the function's last line; 0 when unknown
};

// A call `itasc.raise(event, target)` with a literal target in one of the chart's files.
struct RaiseSite {
  std::string event;  // empty when the event is no literal
  std::string target;
  SourceRegion where;  // the line of the call
};

// A call `itasc.<function>(...)` in one of the chart's files: `itasc check` checks the function
// against the engine's API and a literal first argument (a task, a generator) against the model.
struct HostCallSite {
  std::string function;     // "enable_task", "start_generator", "set_priority", "raise", ...
  std::string name;         // the literal first argument (when `literal`)
  bool literal = true;      // the first argument is a string literal
  bool has_number = false;  // the second argument is a number literal (set_priority's level)
  double number = 0.0;
  SourceRegion where;  // the line of the call
};

// Heterogeneous lookup, so that sending a known event by string_view allocates nothing.
struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const noexcept {
    return std::hash<std::string_view>{}(s);
  }
};

struct ChartModel {
  std::string file;         // the FSM file, as given to the loader
  std::vector<Node> nodes;  // nodes[0] is the root
  std::vector<Transition> transitions;
  std::vector<std::string> events;  // EventId -> name (every event named anywhere)
  std::unordered_map<std::string, EventId, StringHash, std::equal_to<>> event_index;
  std::vector<std::string> raised_events;  // found in send_events/raise calls of the loaded files
  std::vector<std::string>
      external_events;                 // the root's `external_events = {...}` (sent by others)
  std::vector<ActionSource> actions;   // every action function, in load order
  std::vector<RaiseSite> raise_sites;  // itasc.raise calls with a literal target
  std::vector<HostCallSite> host_calls;  // itasc.* calls (literal first argument or not)

  // The action whose function spans `line` of `file` most narrowly; null when none does.
  const ActionSource* action_at(const std::string& file, int line) const;

  NodeId find(std::string_view fqn) const;  // kNoNode when absent
  EventId find_event(std::string_view name) const;
  EventId intern_event(std::string_view name);
  const std::string& event_name(EventId e) const { return events[static_cast<std::size_t>(e)]; }
  std::string transition_label(TransitionId t) const;  // "root.a -> root.b"
};

// Why a step or run ended.
enum class StepStatus : std::uint8_t {
  Idle,          // nothing queued and no doo to resume (or the doo yielded `true`: idle)
  Busy,          // the n steps were taken and there is more to do
  ActionFailed,  // an entry/exit/effect/guard/doo raised an error or hit a sandbox limit; the
                 // step still completed (as rFSM does) and the diagnostics say what failed
  EnterFailed,   // no enabled transition out of root.initial: the chart is not started
  StepLimit,     // run() stopped after RunLimits::max_steps (a doo that never idles, a cycle
                 // of transitions raising events for each other, or a chain longer than that)
  EventLimit,    // more events were raised than the queue holds (RunLimits::max_queued_events);
                 // the rest were dropped and the diagnostics say which action raised them
};
std::string_view step_status_name(StepStatus s);

struct StepResult {
  StepStatus status = StepStatus::Idle;
  int steps = 0;        // steps counted as rFSM counts them: entering, a transition, a doo run
  int transitions = 0;  // compound transitions executed
};

enum class DooResult : std::uint8_t { Yielded, YieldedIdle, Finished, Failed };

// Everything that happens in a chart, for the runtime's hooks, traces and tests. All callbacks
// run synchronously inside step(); they must not step the same chart.
class ChartObserver {
 public:
  virtual ~ChartObserver() = default;
  virtual void on_step(const Chart& /*chart*/, std::span<const EventId> /*events*/) {}
  virtual void on_enter(const Chart& /*chart*/, NodeId /*state*/) {}  // after its entry action
  virtual void on_exit(const Chart& /*chart*/, NodeId /*state*/) {}   // after its exit action
  virtual void on_transition(const Chart& /*chart*/, TransitionId /*t*/) {}  // before the effect
  virtual void on_raise(const Chart& /*chart*/, EventId /*e*/) {}  // queued for a later step
  virtual void on_doo(const Chart& /*chart*/, NodeId /*state*/, DooResult /*r*/) {}
  virtual void on_no_transition(const Chart& /*chart*/, std::span<const EventId> /*events*/) {}
};

struct RunLimits {
  int max_steps = 10'000;  // run(): a chart that keeps itself busy longer than this is stuck
  // Events waiting for the next step, at most (the queue is allocated once, at load): an action
  // raising events in a loop is stopped here instead of growing the queue without end.
  int max_queued_events = 256;
  // Distinct event names a chart learns at run time beyond those of its file (an event no
  // transition names still reaches traces); names beyond this are dropped.
  int max_unknown_events = 256;
};

class Chart {
 public:
  ~Chart();
  Chart(const Chart&) = delete;
  Chart& operator=(const Chart&) = delete;

  const ChartModel& model() const { return model_; }
  const std::string& file() const { return model_.file; }

  // Queue events for the next step. Unknown names are interned (they enable nothing but show up
  // in traces). A known name allocates nothing.
  void send_event(std::string_view event);
  void send_event(EventId event);
  void send_events(std::initializer_list<std::string_view> events);
  void send_events(std::span<const std::string> events);
  // Makes `events` known to the chart as if its file named them. A host that sends the chart
  // events its file does not name (a bus broadcasting every event to every level) calls this
  // once before stepping: sending a known name allocates nothing, whereas learning one while
  // stepping allocates (and counts against RunLimits::max_unknown_events).
  void know_events(std::span<const std::string> events);

  // Up to n steps (rFSM's rfsm.step(fsm, n)): a step that consumes events without an enabled
  // transition is not counted. Returns Idle as soon as there is nothing to do.
  StepResult step(int n = 1) noexcept;
  // Steps until idle (rFSM's rfsm.run(fsm)).
  StepResult run() noexcept;

  bool started() const { return started_; }
  NodeId active_leaf() const { return active_.empty() ? kNoNode : active_.back(); }
  std::string_view active_leaf_fqn() const;  // "" before the first step
  // The active states, root first, leaf last.
  std::span<const NodeId> active_configuration() const { return active_; }
  std::vector<std::string> active_fqns() const;
  bool is_active(NodeId n) const;
  bool is_active(std::string_view fqn) const;
  std::span<const EventId> queued_events() const { return pending_; }
  bool idle() const;  // the next step would do nothing

  // Forget the active configuration and the queue; the next step enters via root.initial.
  void reset();

  // Observers are not owned and must outlive the chart (or be removed).
  void add_observer(ChartObserver* o);
  void remove_observer(ChartObserver* o);
  // Convenience hooks (the runtime's enable/disable of tasks on state changes).
  void on_enter(std::function<void(const Chart&, NodeId)> fn);
  void on_exit(std::function<void(const Chart&, NodeId)> fn);

  // Problems found while stepping (failed actions), oldest first.
  const Diagnostics& diagnostics() const { return runtime_diags_; }
  Diagnostics take_diagnostics();

  // The host this chart was loaded by (its sandbox runs the actions).
  FsmHost& host() const { return *host_; }
  // Read at each step; max_queued_events only up to the value at load (the queue's capacity).
  RunLimits& run_limits() { return run_limits_; }

  struct LuaRefs;  // registry references of the Lua functions and tables (loader detail)

 private:
  friend class FsmHost;
  friend struct ChartAccess;
  Chart(FsmHost& host, ChartModel model);

  bool step_once(StepResult& r);
  bool enter_chart(StepResult& r);
  bool find_path(NodeId from, std::span<const EventId> events, int depth);
  bool enabled(TransitionId t, std::span<const EventId> events);
  void exec_path(std::span<const EventId> events, StepResult& r);
  void exec_transition(TransitionId t, std::span<const EventId> events, StepResult& r);
  void enter_state(NodeId s, StepResult& r);
  void exit_state(NodeId s, StepResult& r);
  NodeId lca(NodeId src, NodeId tgt) const;
  void raise(EventId e);
  void queue_overflow(EventId e);
  void run_doo(StepResult& r, bool& idle_out);
  void step_limit_diagnostic();

  FsmHost* host_;
  ChartModel model_;
  std::unique_ptr<LuaRefs> refs_;
  std::vector<NodeId> active_;           // root ... leaf
  std::vector<NodeId> active_child_;     // per node
  std::vector<std::uint8_t> leaf_done_;  // per node
  std::vector<EventId> pending_;         // queued for the next step
  std::vector<EventId> current_;         // the events of the running step
  std::vector<TransitionId> path_;       // the compound transition being searched/executed
  std::vector<ChartObserver*> observers_;
  std::vector<std::unique_ptr<ChartObserver>> owned_observers_;
  Diagnostics runtime_diags_;
  RunLimits run_limits_;
  std::size_t queue_capacity_ = 0;      // pending_'s, fixed at load
  std::size_t known_events_ = 0;        // events of the file; later ones are learnt at run time
  std::vector<std::uint32_t> entered_;  // per node: the step() call that last entered it
  std::uint32_t step_call_ = 0;
  NodeId reentered_ = kNoNode;  // the first state entered twice in this step() call
  int running_action_ = -1;     // index into model_.actions while an action runs
  bool failed_ = false;         // an action failed during the current step/run call
  bool overflowed_ = false;     // events were dropped during the current step/run call
  bool started_ = false;
  bool idle_doo_ = false;  // the last doo resume yielded `true`
};

// Graphviz dot of the chart: composite states as clusters, connectors as points, transitions
// labelled with their events, [guard] and pn.
std::string to_dot(const ChartModel& model);

}  // namespace itasc::fsm
