// Internal: how a Chart holds on to its Lua functions and calls them through the sandbox, and
// what the four Lua-facing parts of the statechart host share:
//   rfsm_api.cpp   the Lua-side `rfsm` table and the host functions behind Lua names,
//   loader.cpp     the table walker that turns an rFSM file's tables into a ChartModel,
//   resolve.cpp    name resolution (no Lua; resolve.hpp),
//   lua_calls.cpp  the calls from a stepping chart into its Lua actions.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

struct lua_State;

namespace itasc::fsm {

// Registry references (LUA_NOREF = -2 when absent), one slot per node / transition.
struct Chart::LuaRefs {
  lua_State* L = nullptr;
  int root_table = -2;
  std::vector<int> node_table;
  std::vector<int> entry, exit, doo, doo_thread;
  std::vector<int> trans_table, guard, effect;
  // Per node / transition: the index of the action in ChartModel::actions (its model path and
  // lines, for diagnostics), -1 when absent. Built at load, so that stepping formats no strings.
  std::vector<int> entry_action, exit_action, doo_action, guard_action, effect_action;
  // The `events` argument of guards and effects, made once and refilled for every call, and the
  // chart's event names as Lua strings by EventId + 1, so that a call allocates nothing. The
  // table is the same on every call: a guard that keeps it sees the next call's events.
  int events_arg = -2;
  int event_strings = -2;
  int events_arg_len = 0;
};

// Lets the loader build a Chart (whose constructor is private) and hand it its references.
struct ChartAccess {
  static std::unique_ptr<Chart> make(FsmHost& host, ChartModel model,
                                     std::unique_ptr<Chart::LuaRefs> refs) {
    std::unique_ptr<Chart> c(new Chart(host, std::move(model)));
    c->refs_ = std::move(refs);
    return c;
  }
  static Chart::LuaRefs& refs(Chart& c) { return *c.refs_; }
  static Chart*& current(FsmHost& h) { return h.current_; }
  static int& running_action(Chart& c) { return c.running_action_; }
};

namespace detail {

// Registry keys of the rfsm objects and the host (rfsm_api.cpp installs them).
inline const char* const kStateMt = "itasc.rfsm.state";
inline const char* const kTransMt = "itasc.rfsm.trans";
inline const char* const kConnMt = "itasc.rfsm.conn";
inline const char* const kSrcFile = "itasc.rfsm.srcfile";  // weak-keyed: object -> file
inline const char* const kSrcLine = "itasc.rfsm.srcline";  // weak-keyed: object -> line
inline const char* const kCharts = "itasc.rfsm.charts";    // weak-keyed: root table -> Chart*
inline const char* const kHostKey = "itasc.rfsm.host";

// What rfsm.state / rfsm.transition / rfsm.connector made a table into (by its metatable).
enum class ObjKind : std::uint8_t { None, State, Trans, Conn };
ObjKind kind_of(lua_State* L, int idx);

enum class CallResult : std::uint8_t { True, False, Failed };

// entry(fsm, state, 'entry') / exit(fsm, state, 'exit')
bool call_state_action(Chart& chart, NodeId s, bool entry, Diagnostics& diags);
// effect(fsm, transition, 'effect', events)
bool call_effect(Chart& chart, TransitionId t, std::span<const EventId> events, Diagnostics& diags);
// guard(transition, events): False when it returns false or nil... as rFSM: only `false` disables
CallResult call_guard(Chart& chart, TransitionId t, std::span<const EventId> events,
                      Diagnostics& diags);
// Resumes (creating on first use) the doo coroutine of leaf `s`.
DooResult resume_doo(Chart& chart, NodeId s, Diagnostics& diags);
void release_doo(Chart& chart, NodeId s);
// (Re)makes the events argument and the Lua strings of the chart's event names (at load and
// when the host adds known events); without them a call builds a fresh table.
void cache_event_names(Chart& chart);
void release_refs(Chart::LuaRefs& refs);
// Unlinks the chart's root table from the chart (before it is destroyed).
void forget_chart(Chart& chart);

}  // namespace detail
}  // namespace itasc::fsm
