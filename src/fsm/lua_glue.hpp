// Internal: how a Chart holds on to its Lua functions and calls them through the sandbox.
#pragma once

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
  // Model paths for diagnostics: "root.hello.entry", "root[2].guard".
  std::vector<std::string> entry_what, exit_what, doo_what, guard_what, effect_what;
};

namespace detail {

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
void release_refs(Chart::LuaRefs& refs);
// Unlinks the chart's root table from the chart (before it is destroyed).
void forget_chart(Chart& chart);

}  // namespace detail
}  // namespace itasc::fsm
