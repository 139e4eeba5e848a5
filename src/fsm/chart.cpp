// The step algorithm (rFSM's): a step takes all queued events; the active configuration is
// searched from the root down (outer transitions first, higher pn first) for one enabled
// compound transition, which runs as exit up to the least common ancestor, effect, entry down.
// Without events, the active leaf's doo is resumed. An idle step touches no Lua.
#include <algorithm>

#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"
#include "lua_glue.hpp"

namespace itasc::fsm {

namespace {
constexpr int kMaxPathSegments = 32;  // a compound transition through connectors, at most
}

std::string_view step_status_name(StepStatus s) {
  switch (s) {
    case StepStatus::Idle:
      return "idle";
    case StepStatus::Busy:
      return "busy";
    case StepStatus::ActionFailed:
      return "an action failed";
    case StepStatus::EnterFailed:
      return "no enabled transition out of root.initial";
    case StepStatus::StepLimit:
      return "step limit reached";
    case StepStatus::EventLimit:
      return "event queue full";
  }
  return "?";
}

NodeId ChartModel::find(std::string_view fqn) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].fqn == fqn) return static_cast<NodeId>(i);
  }
  return kNoNode;
}

EventId ChartModel::find_event(std::string_view name) const {
  const auto it = event_index.find(name);
  return it == event_index.end() ? kNoEvent : it->second;
}

EventId ChartModel::intern_event(std::string_view name) {
  if (const EventId e = find_event(name); e != kNoEvent) return e;
  const auto id = static_cast<EventId>(events.size());
  events.emplace_back(name);
  event_index.emplace(std::string(name), id);
  return id;
}

const ActionSource* ChartModel::action_at(const std::string& file, int line) const {
  const ActionSource* best = nullptr;
  for (const ActionSource& a : actions) {
    if (a.where.file != file || a.where.line > line || a.last_line < line) continue;
    if (best == nullptr || a.last_line - a.where.line < best->last_line - best->where.line)
      best = &a;
  }
  return best;
}

std::string ChartModel::transition_label(TransitionId t) const {
  const Transition& tr = transitions[static_cast<std::size_t>(t)];
  auto name = [this](NodeId n) {
    return n == kNoNode ? std::string("?") : nodes[static_cast<std::size_t>(n)].fqn;
  };
  return name(tr.src) + " -> " + name(tr.written_tgt != kNoNode ? tr.written_tgt : tr.tgt);
}

namespace {
class FunctionObserver : public ChartObserver {
 public:
  std::function<void(const Chart&, NodeId)> enter, exit;
  void on_enter(const Chart& c, NodeId s) override {
    if (enter) enter(c, s);
  }
  void on_exit(const Chart& c, NodeId s) override {
    if (exit) exit(c, s);
  }
};
}  // namespace

Chart::Chart(FsmHost& host, ChartModel model) : host_(&host), model_(std::move(model)) {
  const std::size_t n = model_.nodes.size();
  active_child_.assign(n, kNoNode);
  leaf_done_.assign(n, 0);
  int depth = 0;
  for (const Node& nd : model_.nodes) depth = std::max(depth, nd.depth);
  active_.reserve(static_cast<std::size_t>(depth) + 1);
  entered_.assign(n, 0);
  // The queue and the table of event names never grow while stepping: both are sized here.
  queue_capacity_ = static_cast<std::size_t>(std::max(1, run_limits_.max_queued_events));
  pending_.reserve(queue_capacity_);
  current_.reserve(queue_capacity_);
  path_.reserve(kMaxPathSegments);
  pending_.push_back(model_.intern_event("e_init_fsm"));
  known_events_ = model_.events.size();
  const std::size_t most =
      known_events_ + static_cast<std::size_t>(std::max(0, run_limits_.max_unknown_events));
  model_.events.reserve(most);
  model_.event_index.reserve(most);
}

Chart::~Chart() {
  if (refs_) {
    detail::forget_chart(*this);
    detail::release_refs(*refs_);
  }
}

void Chart::send_event(std::string_view event) {
  EventId e = model_.find_event(event);
  if (e == kNoEvent) {
    // Learnt at run time (it enables nothing, but traces show it), up to a bound.
    if (model_.events.size() >=
        known_events_ + static_cast<std::size_t>(std::max(0, run_limits_.max_unknown_events))) {
      if (!overflowed_) {
        overflowed_ = true;
        const ActionSource* a = running_action_ >= 0
                                    ? &model_.actions[static_cast<std::size_t>(running_action_)]
                                    : nullptr;
        runtime_diags_.error(a != nullptr ? a->path : "root",
                             "more than " + std::to_string(run_limits_.max_unknown_events) +
                                 " different event names that no transition of " + model_.file +
                                 " uses were sent to the chart; '" + std::string(event) +
                                 "' and later ones are dropped",
                             a != nullptr ? a->where : model_.nodes[0].where,
                             "events made up at run time (a number in the name?) reach no "
                             "transition; send the events the chart names");
      }
      return;
    }
    e = model_.intern_event(event);
  }
  raise(e);
}

void Chart::know_events(std::span<const std::string> events) {
  for (const std::string& e : events) (void)model_.intern_event(e);
  known_events_ = model_.events.size();
  const std::size_t most =
      known_events_ + static_cast<std::size_t>(std::max(0, run_limits_.max_unknown_events));
  model_.events.reserve(most);
  model_.event_index.reserve(most);
  if (refs_) detail::cache_event_names(*this);
}

void Chart::send_event(EventId event) {
  if (event >= 0 && static_cast<std::size_t>(event) < model_.events.size()) raise(event);
}

void Chart::send_events(std::initializer_list<std::string_view> events) {
  for (std::string_view e : events) send_event(e);
}

void Chart::send_events(std::span<const std::string> events) {
  for (const std::string& e : events) send_event(e);
}

void Chart::raise(EventId e) {
  if (pending_.size() >= queue_capacity_) {
    queue_overflow(e);
    return;
  }
  pending_.push_back(e);
  for (ChartObserver* o : observers_) o->on_raise(*this, e);
}

// Once per step() call: which action (or the host) filled the queue, with its line.
void Chart::queue_overflow(EventId e) {
  if (overflowed_) return;
  overflowed_ = true;
  const ActionSource* a =
      running_action_ >= 0 ? &model_.actions[static_cast<std::size_t>(running_action_)] : nullptr;
  const NodeId l = active_leaf();
  const std::string& state = model_.nodes[static_cast<std::size_t>(l == kNoNode ? 0 : l)].fqn;
  std::string who = a != nullptr ? "its action " + a->path : "the host";
  runtime_diags_.error(
      a != nullptr ? a->path : state,
      "the event queue of the chart is full (" + std::to_string(queue_capacity_) +
          " events) while in " + state + ": " + who + " raised more events than one step can " +
          "take; '" + model_.event_name(e) + "' and later ones are dropped",
      a != nullptr ? a->where : model_.nodes[static_cast<std::size_t>(l == kNoNode ? 0 : l)].where,
      "raise each event once (a loop around rfsm.send_events or itasc.raise?); the queue holds "
      "RunLimits::max_queued_events events");
}

std::string_view Chart::active_leaf_fqn() const {
  const NodeId l = active_leaf();
  return l == kNoNode ? std::string_view()
                      : std::string_view(model_.nodes[static_cast<std::size_t>(l)].fqn);
}

std::vector<std::string> Chart::active_fqns() const {
  std::vector<std::string> out;
  for (NodeId n : active_) out.push_back(model_.nodes[static_cast<std::size_t>(n)].fqn);
  return out;
}

bool Chart::is_active(NodeId n) const {
  return std::find(active_.begin(), active_.end(), n) != active_.end();
}

bool Chart::is_active(std::string_view fqn) const {
  for (NodeId n : active_) {
    if (model_.nodes[static_cast<std::size_t>(n)].fqn == fqn) return true;
  }
  return false;
}

bool Chart::idle() const {
  if (!started_ || !pending_.empty()) return false;
  const NodeId l = active_leaf();
  return l == kNoNode || leaf_done_[static_cast<std::size_t>(l)] != 0 ||
         !model_.nodes[static_cast<std::size_t>(l)].has_doo;
}

void Chart::reset() {
  for (std::size_t i = 0; i < model_.nodes.size(); ++i)
    detail::release_doo(*this, static_cast<NodeId>(i));
  active_.clear();
  std::fill(active_child_.begin(), active_child_.end(), kNoNode);
  std::fill(leaf_done_.begin(), leaf_done_.end(), 0);
  pending_.clear();
  pending_.push_back(model_.intern_event("e_init_fsm"));
  started_ = false;
}

void Chart::add_observer(ChartObserver* o) { observers_.push_back(o); }

void Chart::remove_observer(ChartObserver* o) {
  observers_.erase(std::remove(observers_.begin(), observers_.end(), o), observers_.end());
}

void Chart::on_enter(std::function<void(const Chart&, NodeId)> fn) {
  auto o = std::make_unique<FunctionObserver>();
  o->enter = std::move(fn);
  observers_.push_back(o.get());
  owned_observers_.push_back(std::move(o));
}

void Chart::on_exit(std::function<void(const Chart&, NodeId)> fn) {
  auto o = std::make_unique<FunctionObserver>();
  o->exit = std::move(fn);
  observers_.push_back(o.get());
  owned_observers_.push_back(std::move(o));
}

Diagnostics Chart::take_diagnostics() {
  Diagnostics out = std::move(runtime_diags_);
  runtime_diags_ = Diagnostics();
  return out;
}

StepResult Chart::run() noexcept {
  StepResult r = step(run_limits_.max_steps);
  if (r.status == StepStatus::Busy) {
    r.status = StepStatus::StepLimit;
    step_limit_diagnostic();
  }
  return r;
}

// Why run() did not come to rest: a doo that never yields idle, a cycle (some state entered
// twice within the run), or, with no state entered twice, a finite chain longer than the limit.
void Chart::step_limit_diagnostic() {
  const NodeId l = active_leaf();
  const Node& at = model_.nodes[static_cast<std::size_t>(l == kNoNode ? 0 : l)];
  std::string why = "run() stopped after " + std::to_string(run_limits_.max_steps) + " steps";
  std::string help;
  if (pending_.empty() && l != kNoNode && at.has_doo) {
    why += ": the doo of " + at.fqn + " never yields idle";
    help = "yield true (rfsm.yield(true)) when the doo has nothing to do until the next step";
  } else if (reentered_ != kNoNode) {
    const Node& again = model_.nodes[static_cast<std::size_t>(reentered_)];
    why += ": an endless loop: " + again.fqn +
           " was entered again within the same run (transitions keep raising events for each "
           "other)";
    help = "a transition back into " + again.fqn +
           " needs an event that is not raised on every pass, or a guard";
  } else {
    why +=
        " in a chain of transitions that never entered a state twice: not an endless loop, "
        "but longer than the limit of " +
        std::to_string(run_limits_.max_steps) + " steps per run; " + at.fqn +
        " is where it stopped";
    help =
        "a chart this long needs a higher step limit (RunLimits::max_steps); or let the chain "
        "wait for an event between its parts";
  }
  runtime_diags_.error(l == kNoNode ? "root" : at.fqn, std::move(why), at.where, std::move(help));
}

StepResult Chart::step(int n) noexcept {
  StepResult r;
  failed_ = false;
  overflowed_ = false;
  reentered_ = kNoNode;
  ++step_call_;
  bool idle = false;
  // Steps that consume events without a transition do not count (rFSM), so bound them apart.
  int uncounted = 0;
  while (n > 0) {
    if (started_ && pending_.empty()) {
      const NodeId l = active_leaf();
      if (l == kNoNode || leaf_done_[static_cast<std::size_t>(l)] != 0 ||
          !model_.nodes[static_cast<std::size_t>(l)].has_doo) {
        idle = true;  // the cheap path: nothing to do, no Lua
        break;
      }
    }
    if (!step_once(r)) {
      if (!started_) {
        r.status = StepStatus::EnterFailed;
        return r;
      }
      if (++uncounted > 4 * run_limits_.max_steps) break;
      continue;
    }
    --n;
    ++r.steps;
    if (idle_doo_ && pending_.empty()) {
      idle = true;  // the doo yielded `true`: idle until the next step
      break;
    }
  }
  if (!idle) idle = this->idle();
  r.status = overflowed_ ? StepStatus::EventLimit
             : failed_   ? StepStatus::ActionFailed
                         : (idle ? StepStatus::Idle : StepStatus::Busy);
  return r;
}

// One rFSM step. Returns whether it counts as a step (entering, a transition, a doo run).
bool Chart::step_once(StepResult& r) {
  current_.swap(pending_);
  pending_.clear();
  idle_doo_ = false;
  bool counted = false;
  if (!started_) {
    for (ChartObserver* o : observers_) o->on_step(*this, current_);
    counted = enter_chart(r);
    if (!counted) {
      runtime_diags_.error("root.initial",
                           "no enabled transition out of root.initial: the chart did not start",
                           model_.nodes[0].where,
                           "the transition from 'initial' needs no events (or one that is queued) "
                           "and a guard that is true");
    }
  } else if (!current_.empty()) {
    for (ChartObserver* o : observers_) o->on_step(*this, current_);
    path_.clear();
    bool found = false;
    for (std::size_t i = 0; i < active_.size() && !found; ++i) {
      found = find_path(active_[i], current_, 0);
    }
    if (found) {
      exec_path(current_, r);
      counted = true;
    } else {
      for (ChartObserver* o : observers_) o->on_no_transition(*this, current_);
    }
  } else {
    bool idle = false;
    run_doo(r, idle);
    idle_doo_ = idle;
    counted = true;
  }
  current_.clear();
  return counted;
}

bool Chart::enter_chart(StepResult& r) {
  const Node& root = model_.nodes[0];
  path_.clear();
  if (root.initial == kNoNode || !find_path(root.initial, current_, 0)) return false;
  started_ = true;
  enter_state(0, r);
  exec_path(current_, r);
  return true;
}

bool Chart::enabled(TransitionId t, std::span<const EventId> events) {
  const Transition& tr = model_.transitions[static_cast<std::size_t>(t)];
  if (!tr.events.empty()) {
    bool hit = false;
    for (EventId e : events) {
      if (std::find(tr.events.begin(), tr.events.end(), e) != tr.events.end()) {
        hit = true;
        break;
      }
    }
    if (!hit) return false;
  }
  if (!tr.has_guard) return true;
  switch (detail::call_guard(*this, t, events, runtime_diags_)) {
    case detail::CallResult::True:
      return true;
    case detail::CallResult::False:
      return false;
    case detail::CallResult::Failed:
      failed_ = true;
      return false;
  }
  return false;
}

// Depth first, in pn order: the first chain of enabled transitions that ends in a state.
bool Chart::find_path(NodeId from, std::span<const EventId> events, int depth) {
  if (depth >= kMaxPathSegments) return false;
  for (TransitionId t : model_.nodes[static_cast<std::size_t>(from)].out) {
    if (!enabled(t, events)) continue;
    path_.push_back(t);
    const NodeId tgt = model_.transitions[static_cast<std::size_t>(t)].tgt;
    if (model_.nodes[static_cast<std::size_t>(tgt)].is_state()) return true;
    if (find_path(tgt, events, depth + 1)) return true;
    path_.pop_back();
  }
  return false;
}

void Chart::exec_path(std::span<const EventId> events, StepResult& r) {
  for (std::size_t i = 0; i < path_.size(); ++i) exec_transition(path_[i], events, r);
  ++r.transitions;
}

NodeId Chart::lca(NodeId src, NodeId tgt) const {
  auto parent = [this](NodeId n) { return model_.nodes[static_cast<std::size_t>(n)].parent; };
  auto depth = [this](NodeId n) { return model_.nodes[static_cast<std::size_t>(n)].depth; };
  NodeId a = parent(src);
  NodeId b = parent(tgt);
  if (a == kNoNode || b == kNoNode) return 0;
  while (depth(a) > depth(b)) a = parent(a);
  while (depth(b) > depth(a)) b = parent(b);
  while (a != b) {
    a = parent(a);
    b = parent(b);
  }
  return a;
}

void Chart::exec_transition(TransitionId t, std::span<const EventId> events, StepResult& r) {
  const Transition& tr = model_.transitions[static_cast<std::size_t>(t)];
  const NodeId l = lca(tr.src, tr.tgt);
  // Exit: the highest node between the source and the LCA, with everything active inside it.
  NodeId top = tr.src;
  while (model_.nodes[static_cast<std::size_t>(top)].parent != l) {
    top = model_.nodes[static_cast<std::size_t>(top)].parent;
  }
  if (model_.nodes[static_cast<std::size_t>(top)].is_state() && is_active(top)) exit_state(top, r);
  for (ChartObserver* o : observers_) o->on_transition(*this, t);
  if (tr.has_effect && !detail::call_effect(*this, t, events, runtime_diags_)) failed_ = true;
  // Enter: from below the LCA down to the target.
  NodeId chain[64];
  int n = 0;
  for (NodeId w = tr.tgt; w != l && w != kNoNode && n < 64;
       w = model_.nodes[static_cast<std::size_t>(w)].parent) {
    chain[n++] = w;
  }
  for (int i = n - 1; i >= 0; --i) {
    if (!is_active(chain[i])) enter_state(chain[i], r);
  }
}

void Chart::enter_state(NodeId s, StepResult& r) {
  const Node& nd = model_.nodes[static_cast<std::size_t>(s)];
  if (!nd.is_state()) return;
  if (nd.parent != kNoNode) active_child_[static_cast<std::size_t>(nd.parent)] = s;
  active_.push_back(s);
  std::uint32_t& stamp = entered_[static_cast<std::size_t>(s)];
  if (stamp == step_call_ && reentered_ == kNoNode) reentered_ = s;
  stamp = step_call_;
  if (nd.has_entry && !detail::call_state_action(*this, s, true, runtime_diags_)) failed_ = true;
  for (ChartObserver* o : observers_) o->on_enter(*this, s);
  if (nd.is_leaf()) {
    detail::release_doo(*this, s);  // a fresh doo on every entry
    if (!nd.has_doo) {
      leaf_done_[static_cast<std::size_t>(s)] = 1;
      raise(nd.done_event);
    } else {
      leaf_done_[static_cast<std::size_t>(s)] = 0;
    }
  }
  (void)r;
}

void Chart::exit_state(NodeId s, StepResult& r) {
  const Node& nd = model_.nodes[static_cast<std::size_t>(s)];
  if (!nd.is_state()) return;
  if (nd.is_composite()) {
    const NodeId child = active_child_[static_cast<std::size_t>(s)];
    if (child != kNoNode) exit_state(child, r);
  }
  if (nd.parent != kNoNode) active_child_[static_cast<std::size_t>(nd.parent)] = kNoNode;
  if (!active_.empty() && active_.back() == s) active_.pop_back();
  if (nd.has_exit && !detail::call_state_action(*this, s, false, runtime_diags_)) failed_ = true;
  if (nd.is_leaf()) {
    detail::release_doo(*this, s);
    leaf_done_[static_cast<std::size_t>(s)] = 0;
  }
  for (ChartObserver* o : observers_) o->on_exit(*this, s);
}

void Chart::run_doo(StepResult& r, bool& idle_out) {
  (void)r;
  idle_out = true;
  const NodeId l = active_leaf();
  if (l == kNoNode) return;
  const auto i = static_cast<std::size_t>(l);
  if (leaf_done_[i] != 0 || !model_.nodes[i].has_doo) return;
  const DooResult res = detail::resume_doo(*this, l, runtime_diags_);
  switch (res) {
    case DooResult::Finished:
      leaf_done_[i] = 1;
      raise(model_.nodes[i].done_event);
      idle_out = false;
      break;
    case DooResult::Failed:
      leaf_done_[i] = 1;  // as rFSM: a failed doo is over, without a completion event
      failed_ = true;
      break;
    case DooResult::YieldedIdle:
      idle_out = true;
      break;
    case DooResult::Yielded:
      idle_out = false;
      break;
  }
  for (ChartObserver* o : observers_) o->on_doo(*this, l, res);
}

}  // namespace itasc::fsm
