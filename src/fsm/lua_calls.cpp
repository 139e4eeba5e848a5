// Calls from a stepping chart into its Lua actions (entry, exit, doo, guard, effect). Every call
// goes through Sandbox::call_protected: a fresh instruction budget, and an error becomes a
// diagnostic, never a crash.
#include <lua.hpp>

#include <algorithm>

#include "itasc/dsl/sandbox.hpp"
#include "itasc/fsm/host.hpp"
#include "lua_glue.hpp"

namespace itasc::fsm {

namespace detail {
namespace {

// The chart whose action runs, for host functions and rfsm.send_events without an fsm argument.
class CurrentChart {
 public:
  CurrentChart(FsmHost& h, Chart* c) : slot_(ChartAccess::current(h)), saved_(slot_) { slot_ = c; }
  ~CurrentChart() { slot_ = saved_; }
  CurrentChart(const CurrentChart&) = delete;
  CurrentChart& operator=(const CurrentChart&) = delete;

 private:
  Chart*& slot_;
  Chart* saved_;
};

void push_ref(lua_State* L, int ref) {
  if (ref == LUA_NOREF || ref == LUA_REFNIL) {
    lua_pushnil(L);
  } else {
    lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
  }
}

// Stack: fn, args..., events* (light userdata), chart* (light userdata), number of args.
// Fills the events table inside the protected call (the chart's cached one: no allocation;
// a fresh one when there is no cache), then calls fn.
int call_with_events(lua_State* L) {
  const int nargs = static_cast<int>(lua_tointeger(L, -1));
  auto* chart = static_cast<Chart*>(lua_touserdata(L, -2));
  const auto* events = static_cast<const std::span<const EventId>*>(lua_touserdata(L, -3));
  lua_pop(L, 3);
  Chart::LuaRefs& r = ChartAccess::refs(*chart);
  if (r.events_arg == LUA_NOREF || r.event_strings == LUA_NOREF) {
    lua_createtable(L, static_cast<int>(events->size()), 0);
    int i = 1;
    for (EventId e : *events) {
      const std::string& name = chart->model().event_name(e);
      lua_pushlstring(L, name.data(), name.size());
      lua_rawseti(L, -2, i++);
    }
  } else {
    lua_rawgeti(L, LUA_REGISTRYINDEX, r.events_arg);
    const auto len = static_cast<int>(lua_rawlen(L, -1));  // an action may have added some
    lua_rawgeti(L, LUA_REGISTRYINDEX, r.event_strings);
    int i = 1;
    for (EventId e : *events) {
      if (lua_rawgeti(L, -1, e + 1) != LUA_TSTRING) {  // learnt after the cache was made
        lua_pop(L, 1);
        const std::string& name = chart->model().event_name(e);
        lua_pushlstring(L, name.data(), name.size());
        lua_pushvalue(L, -1);
        lua_rawseti(L, -3, e + 1);
      }
      lua_rawseti(L, -3, i++);
    }
    lua_pop(L, 1);  // the names
    for (int k = i; k <= std::max(len, r.events_arg_len); ++k) {
      lua_pushnil(L);
      lua_rawseti(L, -2, k);
    }
    r.events_arg_len = i - 1;
  }
  lua_call(L, nargs + 1, 1);
  return 1;
}

// Stack: chart* (light userdata). Makes the cache of cache_event_names.
int make_event_cache(lua_State* L) {
  auto* chart = static_cast<Chart*>(lua_touserdata(L, 1));
  Chart::LuaRefs& r = ChartAccess::refs(*chart);
  const std::vector<std::string>& names = chart->model().events;
  if (r.events_arg == LUA_NOREF) {
    lua_createtable(L, std::max(1, chart->run_limits().max_queued_events), 0);
    r.events_arg = luaL_ref(L, LUA_REGISTRYINDEX);
    r.events_arg_len = 0;
  }
  const int room =
      static_cast<int>(names.size()) + std::max(0, chart->run_limits().max_unknown_events);
  lua_createtable(L, room, 0);
  for (std::size_t i = 0; i < names.size(); ++i) {
    lua_pushlstring(L, names[i].data(), names[i].size());
    lua_rawseti(L, -2, static_cast<lua_Integer>(i) + 1);
  }
  const int old = r.event_strings;
  r.event_strings = luaL_ref(L, LUA_REGISTRYINDEX);
  if (old != LUA_NOREF) luaL_unref(L, LUA_REGISTRYINDEX, old);
  return 0;
}

struct ResumeCtx {
  Chart::LuaRefs* refs;
  NodeId state;
  DooResult result = DooResult::Failed;
  SourceRegion stuck;  // where the coroutine was when it failed, if that is a file's line
};

// Resumes the doo coroutine of a leaf (creating it on first use) inside the protected call, so
// that the budget is fresh and an error or limit is reported like any other action's.
int resume_protected(lua_State* L) {
  auto* ctx = static_cast<ResumeCtx*>(lua_touserdata(L, 1));
  Chart::LuaRefs& r = *ctx->refs;
  const auto s = static_cast<std::size_t>(ctx->state);
  lua_State* co = nullptr;
  int nargs = 0;
  if (r.doo_thread[s] == LUA_NOREF) {
    co = lua_newthread(L);
    push_ref(L, r.doo[s]);
    push_ref(L, r.root_table);
    push_ref(L, r.node_table[s]);
    lua_pushliteral(L, "doo");
    lua_xmove(L, co, 4);
    nargs = 3;
    r.doo_thread[s] = luaL_ref(L, LUA_REGISTRYINDEX);  // pops the thread
  } else {
    lua_rawgeti(L, LUA_REGISTRYINDEX, r.doo_thread[s]);
    co = lua_tothread(L, -1);
    lua_pop(L, 1);
  }
  int nres = 0;
  const int st = lua_resume(co, L, nargs, &nres);
  if (st == LUA_YIELD) {
    const bool idle = nres > 0 && lua_toboolean(co, -nres) != 0;
    lua_pop(co, nres);
    ctx->result = idle ? DooResult::YieldedIdle : DooResult::Yielded;
    return 0;
  }
  if (st == LUA_OK) {
    lua_pop(co, nres);
    ctx->result = DooResult::Finished;
    return 0;
  }
  ctx->result = DooResult::Failed;
  // A failed coroutine keeps its stack: its innermost Lua frame in a file is where it was (a doo
  // spinning without a yield: the line of its loop).
  lua_Debug ar;
  for (int level = 0; lua_getstack(co, level, &ar) != 0; ++level) {
    if (lua_getinfo(co, "Sl", &ar) == 0 || ar.currentline <= 0) continue;
    const std::string_view f = dsl::chunk_file(L, ar.source);
    if (f.empty()) continue;
    ctx->stuck = SourceRegion{std::string(f), ar.currentline, 0};
    break;
  }
  dsl::note_error_position(co);  // the sandbox takes no position from message text
  lua_xmove(co, L, 1);  // the error object
  return lua_error(L);
}

// The chart's action `action` runs: host functions and rfsm.send_events without an fsm
// argument see the chart, and events it raises beyond the queue's room are reported with it.
class RunningAction {
 public:
  RunningAction(Chart& c, int action)
      : cc_(c.host(), &c), slot_(ChartAccess::running_action(c)), saved_(slot_) {
    slot_ = action;
  }
  ~RunningAction() { slot_ = saved_; }
  RunningAction(const RunningAction&) = delete;
  RunningAction& operator=(const RunningAction&) = delete;

 private:
  CurrentChart cc_;
  int& slot_;
  int saved_;
};

const ActionSource& action_of(const Chart& chart, int action) {
  return chart.model().actions[static_cast<std::size_t>(action)];
}

// Room on the Lua stack for a call, else a diagnostic at the action.
bool stack_room(Chart& chart, int action, Diagnostics& diags) {
  if (lua_checkstack(ChartAccess::refs(chart).L, 12) != 0) return true;
  const ActionSource& a = action_of(chart, action);
  diags.error(a.path, "no Lua stack left to call the action (charts nested in actions?)", a.where);
  return false;
}

// The function and its arguments are on the stack: call_protected, and give the diagnostic of a
// failure the action's own line when Lua's message had none (an error object that is a table,
// the memory limit) or `stuck` when the action is known to have been there.
bool call(Chart& chart, int action, int nargs, int nresults, Diagnostics& diags,
          const SourceRegion* stuck = nullptr) {
  const ActionSource& a = action_of(chart, action);
  Diagnostics got;
  const dsl::RunStatus st = chart.host().sandbox().call_protected(nargs, nresults, a.path, got);
  if (st == dsl::RunStatus::Ok) return true;
  for (Diagnostic d : got.items()) {
    if (stuck != nullptr && !stuck->file.empty() &&
        (st == dsl::RunStatus::InstructionLimit || d.where.line <= 0)) {
      d.where = *stuck;
    } else if (d.where.line <= 0) {
      d.where = a.where;
    }
    if (stuck != nullptr && st == dsl::RunStatus::InstructionLimit) {
      d.message = "the doo did not yield: " + d.message;
      d.help =
          "a doo runs as a coroutine until it yields: call rfsm.yield() inside its loops "
          "(rfsm.yield(true) while it has nothing to do), so that the chart can step";
    }
    diags.add(std::move(d));
  }
  return false;
}

}  // namespace

bool call_state_action(Chart& chart, NodeId s, bool entry, Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(s);
  const int fn = entry ? r.entry[i] : r.exit[i];
  if (fn == LUA_NOREF) return true;
  const int action = entry ? r.entry_action[i] : r.exit_action[i];
  if (!stack_room(chart, action, diags)) return false;
  lua_State* L = r.L;
  RunningAction running(chart, action);
  push_ref(L, fn);
  push_ref(L, r.root_table);
  push_ref(L, r.node_table[i]);
  if (entry) {
    lua_pushliteral(L, "entry");
  } else {
    lua_pushliteral(L, "exit");
  }
  return call(chart, action, 3, 0, diags);
}

bool call_effect(Chart& chart, TransitionId t, std::span<const EventId> events,
                 Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(t);
  if (r.effect[i] == LUA_NOREF) return true;
  if (!stack_room(chart, r.effect_action[i], diags)) return false;
  lua_State* L = r.L;
  RunningAction running(chart, r.effect_action[i]);
  lua_pushcfunction(L, call_with_events);
  push_ref(L, r.effect[i]);
  push_ref(L, r.root_table);
  push_ref(L, r.trans_table[i]);
  lua_pushliteral(L, "effect");
  lua_pushlightuserdata(L, &events);
  lua_pushlightuserdata(L, &chart);
  lua_pushinteger(L, 3);
  return call(chart, r.effect_action[i], 7, 0, diags);
}

CallResult call_guard(Chart& chart, TransitionId t, std::span<const EventId> events,
                      Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(t);
  if (r.guard[i] == LUA_NOREF) return CallResult::True;
  if (!stack_room(chart, r.guard_action[i], diags)) return CallResult::Failed;
  lua_State* L = r.L;
  RunningAction running(chart, r.guard_action[i]);
  lua_pushcfunction(L, call_with_events);
  push_ref(L, r.guard[i]);
  push_ref(L, r.trans_table[i]);
  lua_pushlightuserdata(L, &events);
  lua_pushlightuserdata(L, &chart);
  lua_pushinteger(L, 1);
  if (!call(chart, r.guard_action[i], 5, 1, diags)) return CallResult::Failed;
  // rFSM: only `false` disables; a guard that returns nothing lets the transition pass.
  const bool disabled = lua_isboolean(L, -1) && lua_toboolean(L, -1) == 0;
  lua_pop(L, 1);
  return disabled ? CallResult::False : CallResult::True;
}

DooResult resume_doo(Chart& chart, NodeId s, Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const int action = r.doo_action[static_cast<std::size_t>(s)];
  if (!stack_room(chart, action, diags)) return DooResult::Failed;
  lua_State* L = r.L;
  RunningAction running(chart, action);
  ResumeCtx ctx{&r, s, DooResult::Failed, {}};
  lua_pushcfunction(L, resume_protected);
  lua_pushlightuserdata(L, &ctx);
  if (!call(chart, action, 1, 0, diags, &ctx.stuck)) {
    release_doo(chart, s);
    return DooResult::Failed;
  }
  if (ctx.result == DooResult::Finished) release_doo(chart, s);
  return ctx.result;
}

void cache_event_names(Chart& chart) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  if (r.L == nullptr) return;
  lua_State* L = r.L;
  lua_pushcfunction(L, make_event_cache);
  lua_pushlightuserdata(L, &chart);
  if (lua_pcall(L, 1, 0, 0) != LUA_OK) lua_pop(L, 1);  // out of memory: calls build tables
}

void release_doo(Chart& chart, NodeId s) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  int& ref = r.doo_thread[static_cast<std::size_t>(s)];
  if (ref != LUA_NOREF) {
    luaL_unref(r.L, LUA_REGISTRYINDEX, ref);
    ref = LUA_NOREF;
  }
}

void forget_chart(Chart& chart) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  if (r.L == nullptr || r.root_table == LUA_NOREF) return;
  lua_State* L = r.L;
  lua_getfield(L, LUA_REGISTRYINDEX, kCharts);
  lua_rawgeti(L, LUA_REGISTRYINDEX, r.root_table);
  lua_pushnil(L);
  lua_rawset(L, -3);
  lua_pop(L, 1);
  if (ChartAccess::current(chart.host()) == &chart) ChartAccess::current(chart.host()) = nullptr;
}

void release_refs(Chart::LuaRefs& r) {
  if (r.L == nullptr) return;
  for (auto* v : {&r.node_table, &r.entry, &r.exit, &r.doo, &r.doo_thread, &r.trans_table, &r.guard,
                  &r.effect}) {
    for (int& ref : *v) {
      if (ref != LUA_NOREF) luaL_unref(r.L, LUA_REGISTRYINDEX, ref);
      ref = LUA_NOREF;
    }
  }
  for (int* ref : {&r.events_arg, &r.event_strings}) {
    if (*ref != LUA_NOREF) luaL_unref(r.L, LUA_REGISTRYINDEX, *ref);
    *ref = LUA_NOREF;
  }
  r.root_table = LUA_NOREF;  // it is node_table[0]
}

}  // namespace detail
}  // namespace itasc::fsm
