// The Lua side of the statecharts: the `rfsm` table (rfsm.state{...} and friends tag tables and
// record where they were written; send_events, yield, get_actleaf_fqn, is_active, library), the
// C++ host functions behind Lua names, and the FsmHost that installs them in its sandbox.
#include "itasc/fsm/host.hpp"

#include <lua.hpp>

#include <algorithm>

#include "itasc/core/source.hpp"
#include "lua_glue.hpp"

namespace itasc::fsm {

namespace detail {

ObjKind kind_of(lua_State* L, int idx) {
  if (lua_type(L, idx) != LUA_TTABLE || lua_getmetatable(L, idx) == 0) return ObjKind::None;
  ObjKind k = ObjKind::None;
  for (auto [name, kind] :
       {std::pair{kStateMt, ObjKind::State}, std::pair{kTransMt, ObjKind::Trans},
        std::pair{kConnMt, ObjKind::Conn}}) {
    luaL_getmetatable(L, name);
    const bool eq = lua_rawequal(L, -1, -2) != 0;
    lua_pop(L, 1);
    if (eq) {
      k = kind;
      break;
    }
  }
  lua_pop(L, 1);
  return k;
}

}  // namespace detail

namespace {

using detail::kCharts;
using detail::kConnMt;
using detail::kHostKey;
using detail::kSrcFile;
using detail::kSrcLine;
using detail::kStateMt;
using detail::kTransMt;

FsmHost* host_of(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kHostKey);
  auto* h = static_cast<FsmHost*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return h;
}

// rfsm.state{...}, rfsm.trans{...}, rfsm.conn{...}: tag the table and remember where it was
// written (the line of the call).
int make_object(lua_State* L) {
  const char* mt = lua_tostring(L, lua_upvalueindex(1));
  const char* what = lua_tostring(L, lua_upvalueindex(2));
  if (lua_isnoneornil(L, 1)) {
    lua_settop(L, 0);
    lua_newtable(L);
  }
  if (lua_type(L, 1) != LUA_TTABLE) {
    return luaL_error(L, "%s expects a table (%s{...}), got a %s", what, what, luaL_typename(L, 1));
  }
  lua_settop(L, 1);
  luaL_getmetatable(L, mt);
  lua_setmetatable(L, 1);
  lua_Debug ar;
  if (lua_getstack(L, 1, &ar) != 0 && lua_getinfo(L, "Sl", &ar) != 0) {
    const std::string_view file = dsl::chunk_file(L, ar.source);
    lua_getfield(L, LUA_REGISTRYINDEX, kSrcFile);
    lua_pushvalue(L, 1);
    if (file.empty()) {
      lua_pushstring(L, ar.short_src);
    } else {
      lua_pushlstring(L, file.data(), file.size());
    }
    lua_rawset(L, -3);
    lua_pop(L, 1);
    lua_getfield(L, LUA_REGISTRYINDEX, kSrcLine);
    lua_pushvalue(L, 1);
    lua_pushinteger(L, ar.currentline);
    lua_rawset(L, -3);
    lua_pop(L, 1);
  }
  return 1;
}

// The chart an rfsm.* call means: its `fsm` argument when that is a loaded root, else the chart
// whose action is running.
Chart* chart_arg(lua_State* L, int idx) {
  if (lua_type(L, idx) == LUA_TTABLE) {
    lua_getfield(L, LUA_REGISTRYINDEX, kCharts);
    lua_pushvalue(L, idx);
    lua_rawget(L, -2);
    auto* c = static_cast<Chart*>(lua_touserdata(L, -1));
    lua_pop(L, 2);
    if (c != nullptr) return c;
  }
  FsmHost* h = host_of(L);
  return h != nullptr ? h->current_chart() : nullptr;
}

// rfsm.send_events(fsm, 'e_a', 'e_b', ...): queue events in a chart for its next step.
int send_events(lua_State* L) {
  const int first = lua_type(L, 1) == LUA_TSTRING ? 1 : 2;  // tolerate a missing fsm argument
  Chart* c = chart_arg(L, 1);
  if (c == nullptr) {
    return luaL_error(L,
                      "rfsm.send_events: no chart to send to (call it from an action of a "
                      "running chart)");
  }
  const int n = lua_gettop(L);
  for (int i = first; i <= n; ++i) {
    if (lua_type(L, i) != LUA_TSTRING) {
      return luaL_error(L, "rfsm.send_events: event #%d is a %s, events are strings", i - first + 1,
                        luaL_typename(L, i));
    }
  }
  for (int i = first; i <= n; ++i) {
    std::size_t len = 0;
    const char* s = lua_tolstring(L, i, &len);
    c->send_event(std::string_view(s, len));
  }
  return 0;
}

int get_actleaf_fqn(lua_State* L) {
  Chart* c = chart_arg(L, 1);
  if (c == nullptr || !c->started()) {
    lua_pushnil(L);
    return 1;
  }
  const std::string_view fqn = c->active_leaf_fqn();
  lua_pushlstring(L, fqn.data(), fqn.size());
  return 1;
}

int is_active(lua_State* L) {
  Chart* c = chart_arg(L, 1);
  std::size_t len = 0;
  const char* fqn = luaL_checklstring(L, 2, &len);
  lua_pushboolean(L, c != nullptr && c->is_active(std::string_view(fqn, len)) ? 1 : 0);
  return 1;
}

int yield(lua_State* L) { return lua_yield(L, lua_gettop(L)); }

// rfsm.library("lifecycle.lua"): include a file of the shipped FSM library folder.
int library(lua_State* L) {
  luaL_checkstring(L, 1);
  lua_settop(L, 1);
  lua_getglobal(L, "include");
  if (lua_type(L, -1) != LUA_TFUNCTION) return luaL_error(L, "rfsm.library: no include function");
  lua_pushstring(L, (data_dir() + "/fsm/").c_str());
  lua_pushvalue(L, 1);
  lua_concat(L, 2);
  lua_call(L, 1, LUA_MULTRET);
  return lua_gettop(L) - 1;
}

// A C++ host function behind a Lua name. No C++ object with a destructor may be alive when it
// raises, so the reply is turned into Lua values inside a scope first. The arguments are views
// of the Lua values on the stack (strings are not copied), gathered in an array on the C stack:
// a call with up to kInlineHostArgs arguments allocates nothing.
int host_trampoline(lua_State* L) {
  auto* fn = static_cast<HostFunction*>(lua_touserdata(L, lua_upvalueindex(1)));
  const char* name = lua_tostring(L, lua_upvalueindex(2));
  bool failed = false;
  {
    const int n = lua_gettop(L);
    HostArg inline_args[kInlineHostArgs];
    std::vector<HostArg> more;  // only beyond kInlineHostArgs
    if (n > kInlineHostArgs) more.resize(static_cast<std::size_t>(n));
    HostArg* args = n > kInlineHostArgs ? more.data() : inline_args;
    std::string bad;
    for (int i = 1; i <= n && bad.empty(); ++i) {
      HostArg& a = args[i - 1];
      switch (lua_type(L, i)) {
        case LUA_TNIL:
          a = std::monostate{};
          break;
        case LUA_TBOOLEAN:
          a = lua_toboolean(L, i) != 0;
          break;
        case LUA_TNUMBER:
          a = static_cast<double>(lua_tonumber(L, i));
          break;
        case LUA_TSTRING: {
          std::size_t len = 0;
          const char* s = lua_tolstring(L, i, &len);
          a = std::string_view(s, len);
          break;
        }
        default:
          bad = std::string(name) + ": argument #" + std::to_string(i) + " is a " +
                luaL_typename(L, i) + "; host functions take nil, booleans, numbers and strings";
      }
    }
    HostReply reply;
    if (!bad.empty()) {
      reply = HostReply::fail(std::move(bad));
    } else {
      FsmHost* h = host_of(L);
      try {
        reply = (*fn)(HostCall{name, std::span<const HostArg>(args, static_cast<std::size_t>(n)),
                               h != nullptr ? h->current_chart() : nullptr});
      } catch (const std::exception& e) {
        reply = HostReply::fail(e.what());
      }
      if (!reply.error.empty() && reply.error.rfind(name, 0) != 0) {
        reply.error = std::string(name) + ": " + reply.error;
      }
    }
    if (!reply.error.empty()) {
      lua_pushlstring(L, reply.error.data(), reply.error.size());
      failed = true;
    } else if (auto* b = std::get_if<bool>(&reply.value)) {
      lua_pushboolean(L, *b ? 1 : 0);
    } else if (auto* d = std::get_if<double>(&reply.value)) {
      lua_pushnumber(L, *d);
    } else if (auto* s = std::get_if<std::string>(&reply.value)) {
      lua_pushlstring(L, s->data(), s->size());
    } else {
      lua_pushnil(L);
    }
  }
  if (failed) return lua_error(L);
  return 1;
}

void new_weak_table(lua_State* L, const char* key) {
  lua_newtable(L);
  lua_newtable(L);
  lua_pushliteral(L, "k");
  lua_setfield(L, -2, "__mode");
  lua_setmetatable(L, -2);
  lua_setfield(L, LUA_REGISTRYINDEX, key);
}
}  // namespace

FsmHost::FsmHost(std::string root_dir, dsl::SandboxLimits limits)
    : owned_(std::make_unique<dsl::Sandbox>(std::move(root_dir), limits)), sandbox_(owned_.get()) {
  sandbox_->add_root(data_dir() + "/fsm");
  install_rfsm();
}

FsmHost::FsmHost(dsl::Sandbox& sandbox) : sandbox_(&sandbox) {
  sandbox_->add_root(data_dir() + "/fsm");
  install_rfsm();
}

FsmHost::~FsmHost() {
  lua_State* L = sandbox_->state();
  lua_pushnil(L);
  lua_setfield(L, LUA_REGISTRYINDEX, kHostKey);
}

void FsmHost::install_rfsm() {
  lua_State* L = sandbox_->state();
  lua_pushlightuserdata(L, this);
  lua_setfield(L, LUA_REGISTRYINDEX, kHostKey);
  for (const char* mt : {kStateMt, kTransMt, kConnMt}) {
    luaL_newmetatable(L, mt);
    lua_pushboolean(L, 1);
    lua_setfield(L, -2, "rfsm");
    lua_pop(L, 1);
  }
  new_weak_table(L, kSrcFile);
  new_weak_table(L, kSrcLine);
  new_weak_table(L, kCharts);

  lua_newtable(L);
  struct Ctor {
    const char* name;
    const char* mt;
    const char* shown;
  };
  for (const Ctor& c :
       {Ctor{"state", kStateMt, "rfsm.state"}, Ctor{"simple_state", kStateMt, "rfsm.state"},
        Ctor{"composite_state", kStateMt, "rfsm.state"}, Ctor{"sista", kStateMt, "rfsm.state"},
        Ctor{"csta", kStateMt, "rfsm.state"}, Ctor{"transition", kTransMt, "rfsm.transition"},
        Ctor{"trans", kTransMt, "rfsm.transition"}, Ctor{"connector", kConnMt, "rfsm.connector"},
        Ctor{"conn", kConnMt, "rfsm.connector"}}) {
    lua_pushstring(L, c.mt);
    lua_pushstring(L, c.shown);
    lua_pushcclosure(L, make_object, 2);
    lua_setfield(L, -2, c.name);
  }
  lua_pushcfunction(L, send_events);
  lua_setfield(L, -2, "send_events");
  lua_pushcfunction(L, yield);
  lua_setfield(L, -2, "yield");
  lua_pushcfunction(L, get_actleaf_fqn);
  lua_setfield(L, -2, "get_actleaf_fqn");
  lua_pushcfunction(L, is_active);
  lua_setfield(L, -2, "is_active");
  lua_pushcfunction(L, library);
  lua_setfield(L, -2, "library");
  lua_setglobal(L, "rfsm");
}

void FsmHost::register_function(std::string_view lua_name, HostFunction fn) {
  functions_.push_back(std::make_unique<HostFunction>(std::move(fn)));
  lua_State* L = sandbox_->state();
  const std::string name(lua_name);
  lua_pushglobaltable(L);
  std::size_t start = 0;
  for (std::size_t dot = name.find('.'); dot != std::string::npos; dot = name.find('.', start)) {
    const std::string part = name.substr(start, dot - start);
    lua_pushlstring(L, part.data(), part.size());
    lua_rawget(L, -2);
    if (lua_type(L, -1) != LUA_TTABLE) {
      lua_pop(L, 1);
      lua_newtable(L);
      lua_pushlstring(L, part.data(), part.size());
      lua_pushvalue(L, -2);
      lua_rawset(L, -4);
    }
    lua_remove(L, -2);
    start = dot + 1;
  }
  const std::string leaf = name.substr(start);
  lua_pushlstring(L, leaf.data(), leaf.size());
  lua_pushlightuserdata(L, functions_.back().get());
  lua_pushlstring(L, name.data(), name.size());
  lua_pushcclosure(L, host_trampoline, 2);
  lua_rawset(L, -3);
  lua_pop(L, 1);
}

void FsmHost::declare_event(std::string event) {
  if (std::find(declared_.begin(), declared_.end(), event) == declared_.end()) {
    declared_.push_back(std::move(event));
  }
}

void FsmHost::declare_events(std::span<const std::string> events) {
  for (const std::string& e : events) declare_event(e);
}

}  // namespace itasc::fsm
