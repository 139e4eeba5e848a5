// The Lua side of the statecharts: the `rfsm` table, host functions, and the loader that turns
// the tables an rFSM file returns into a ChartModel.
#include "itasc/fsm/host.hpp"

#include <lua.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <unordered_set>

#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "lua_glue.hpp"

namespace itasc::fsm {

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
};

namespace {

const char* const kStateMt = "itasc.rfsm.state";
const char* const kTransMt = "itasc.rfsm.trans";
const char* const kConnMt = "itasc.rfsm.conn";
const char* const kSrcFile = "itasc.rfsm.srcfile";  // weak-keyed: object -> file
const char* const kSrcLine = "itasc.rfsm.srcline";  // weak-keyed: object -> line
const char* const kCharts = "itasc.rfsm.charts";    // weak-keyed: root table -> Chart*
const char* const kHostKey = "itasc.rfsm.host";

enum class ObjKind { None, State, Trans, Conn };

ObjKind kind_of(lua_State* L, int idx) {
  if (lua_type(L, idx) != LUA_TTABLE || lua_getmetatable(L, idx) == 0) return ObjKind::None;
  ObjKind k = ObjKind::None;
  for (auto [name, kind] : {std::pair{kStateMt, ObjKind::State}, std::pair{kTransMt, ObjKind::Trans},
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
    return luaL_error(L, "rfsm.send_events: no chart to send to (call it from an action of a "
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
// raises, so the reply is turned into Lua values inside a scope first.
int host_trampoline(lua_State* L) {
  auto* fn = static_cast<HostFunction*>(lua_touserdata(L, lua_upvalueindex(1)));
  const char* name = lua_tostring(L, lua_upvalueindex(2));
  bool failed = false;
  {
    std::vector<HostValue> args;
    const int n = lua_gettop(L);
    std::string bad;
    for (int i = 1; i <= n && bad.empty(); ++i) {
      switch (lua_type(L, i)) {
        case LUA_TNIL: args.emplace_back(std::monostate{}); break;
        case LUA_TBOOLEAN: args.emplace_back(lua_toboolean(L, i) != 0); break;
        case LUA_TNUMBER: args.emplace_back(static_cast<double>(lua_tonumber(L, i))); break;
        case LUA_TSTRING: {
          std::size_t len = 0;
          const char* s = lua_tolstring(L, i, &len);
          args.emplace_back(std::string(s, len));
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
        reply = (*fn)(HostCall{name, args, h != nullptr ? h->current_chart() : nullptr});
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

// ---------------------------------------------------------------------------------------------
// Loading: walk the tables (raw access only, so no user metamethod runs), then resolve names.

struct RawTransition {
  TransitionId id;
  NodeId owner;
  std::string src, tgt;
  std::vector<std::string> events;
};

// The engine walks the active path in fixed-size arrays: deeper charts are refused.
constexpr int kMaxDepth = 48;

struct Loader {
  lua_State* L;
  std::string file;
  ChartModel model;
  std::unique_ptr<Chart::LuaRefs> refs = std::make_unique<Chart::LuaRefs>();
  std::vector<RawTransition> raw;
  std::unordered_set<const void*> seen;
  Diagnostics diags;

  SourceRegion where_of(int idx) {
    SourceRegion w;
    idx = lua_absindex(L, idx);
    lua_getfield(L, LUA_REGISTRYINDEX, kSrcFile);
    lua_pushvalue(L, idx);
    lua_rawget(L, -2);
    if (lua_type(L, -1) == LUA_TSTRING) w.file = lua_tostring(L, -1);
    lua_pop(L, 2);
    lua_getfield(L, LUA_REGISTRYINDEX, kSrcLine);
    lua_pushvalue(L, idx);
    lua_rawget(L, -2);
    if (lua_type(L, -1) == LUA_TNUMBER) w.line = static_cast<int>(lua_tointeger(L, -1));
    lua_pop(L, 2);
    if (w.file.empty()) w.file = file;
    return w;
  }

  int ref_value(int idx) {
    lua_pushvalue(L, idx);
    return luaL_ref(L, LUA_REGISTRYINDEX);
  }

  // A function field, or LUA_NOREF; anything else is an error.
  int function_field(int idx, const char* key, const std::string& path, const SourceRegion& w) {
    lua_pushstring(L, key);
    lua_rawget(L, idx);
    int r = LUA_NOREF;
    if (lua_type(L, -1) == LUA_TFUNCTION) {
      r = luaL_ref(L, LUA_REGISTRYINDEX);
      return r;
    }
    if (!lua_isnil(L, -1)) {
      diags.error(path + "." + key,
                  std::string("'") + key + "' must be a function, got a " + luaL_typename(L, -1), w);
    }
    lua_pop(L, 1);
    return r;
  }

  NodeId add_node(int idx, std::string name, NodeId parent, NodeKind kind) {
    const auto id = static_cast<NodeId>(model.nodes.size());
    Node n;
    n.name = std::move(name);
    n.kind = kind;
    n.parent = parent;
    n.where = where_of(idx);
    if (parent == kNoNode) {
      n.fqn = "root";
    } else {
      n.fqn = model.nodes[static_cast<std::size_t>(parent)].fqn + "." + n.name;
      n.depth = model.nodes[static_cast<std::size_t>(parent)].depth + 1;
      model.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
    }
    model.nodes.push_back(std::move(n));
    refs->node_table.push_back(ref_value(idx));
    refs->entry.push_back(LUA_NOREF);
    refs->exit.push_back(LUA_NOREF);
    refs->doo.push_back(LUA_NOREF);
    refs->doo_thread.push_back(LUA_NOREF);
    return id;
  }

  struct Entry {
    std::string key;  // "" for array entries
    lua_Integer index = 0;
    int line = 0;
    ObjKind kind = ObjKind::None;
  };

  void walk_state(int idx, NodeId id) {
    idx = lua_absindex(L, idx);
    // Each level keeps its table on the stack while walking the next: grow it as we go.
    if (lua_checkstack(L, 16) == 0) {
      diags.error(model.nodes[static_cast<std::size_t>(id)].fqn, "states nested too deeply",
                  model.nodes[static_cast<std::size_t>(id)].where);
      return;
    }
    const std::string path = model.nodes[static_cast<std::size_t>(id)].fqn;
    const SourceRegion w = model.nodes[static_cast<std::size_t>(id)].where;
    refs->entry[static_cast<std::size_t>(id)] = function_field(idx, "entry", path, w);
    refs->exit[static_cast<std::size_t>(id)] = function_field(idx, "exit", path, w);
    refs->doo[static_cast<std::size_t>(id)] = function_field(idx, "doo", path, w);

    std::vector<Entry> nodes, transitions;
    const lua_Integer len = static_cast<lua_Integer>(lua_rawlen(L, idx));
    lua_pushnil(L);
    while (lua_next(L, idx) != 0) {
      Entry e;
      e.kind = kind_of(L, -1);
      if (e.kind != ObjKind::None) e.line = where_of(-1).line;
      if (lua_type(L, -2) == LUA_TSTRING) {
        e.key = lua_tostring(L, -2);
        if (e.key.empty() || e.key[0] == '_') {
          // rFSM's metadata convention
        } else if (e.kind == ObjKind::State || e.kind == ObjKind::Conn) {
          nodes.push_back(e);
        } else if (e.kind == ObjKind::Trans) {
          transitions.push_back(e);
        } else if (lua_type(L, -1) == LUA_TFUNCTION && e.key != "entry" && e.key != "exit" &&
                   e.key != "doo") {
          static const std::vector<std::string> fields{"entry", "exit", "doo"};
          const std::string hint = did_you_mean(e.key, fields);
          if (!hint.empty()) {
            diags.warning(path + "." + e.key,
                          "function '" + e.key + "' is not an action of the state and never runs",
                          w, hint);
          }
        }
      } else if (lua_isinteger(L, -2) && lua_tointeger(L, -2) >= 1 && lua_tointeger(L, -2) <= len) {
        e.index = lua_tointeger(L, -2);
        if (e.kind == ObjKind::Trans) {
          transitions.push_back(e);
        } else if (e.kind == ObjKind::State || e.kind == ObjKind::Conn) {
          diags.error(path + "[" + std::to_string(e.index) + "]",
                      std::string("a ") + (e.kind == ObjKind::State ? "state" : "connector") +
                          " needs a name: write it as a dict entry (name = rfsm.state{...}), not as "
                          "array entry #" + std::to_string(e.index),
                      where_of(-1));
        } else {
          diags.error(path + "[" + std::to_string(e.index) + "]",
                      "illegal array entry #" + std::to_string(e.index) + ": not a transition (got a " +
                          luaL_typename(L, -1) + ")",
                      w, "array entries of a state are rfsm.transition{...}");
        }
      }
      lua_pop(L, 1);
    }
    auto by_source = [](const Entry& a, const Entry& b) {
      if (a.line != b.line) return a.line < b.line;
      if (a.index != b.index) return a.index < b.index;
      return a.key < b.key;
    };
    std::sort(nodes.begin(), nodes.end(), by_source);
    std::sort(transitions.begin(), transitions.end(),
              [](const Entry& a, const Entry& b) {
                // array entries in array order first, then named ones by line
                if ((a.index == 0) != (b.index == 0)) return a.index != 0;
                if (a.index != b.index) return a.index < b.index;
                if (a.line != b.line) return a.line < b.line;
                return a.key < b.key;
              });

    for (const Entry& e : nodes) {
      lua_pushstring(L, e.key.c_str());
      lua_rawget(L, idx);
      if (!seen.insert(lua_topointer(L, -1)).second) {
        diags.error(path + "." + e.key,
                    "the same state table is used twice in the chart (a state has one place)",
                    where_of(-1), "build a new table for each place, e.g. with a function");
        lua_pop(L, 1);
        continue;
      }
      const NodeId child = add_node(-1, e.key, id,
                                    e.kind == ObjKind::State ? NodeKind::State : NodeKind::Connector);
      if (e.kind == ObjKind::State && model.nodes[static_cast<std::size_t>(child)].depth < kMaxDepth) {
        walk_state(-1, child);
      } else if (e.kind == ObjKind::State) {
        diags.error(model.nodes[static_cast<std::size_t>(child)].fqn,
                    "states nested deeper than " + std::to_string(kMaxDepth) + " levels",
                    model.nodes[static_cast<std::size_t>(child)].where);
      }
      if (e.key == "initial" && e.kind == ObjKind::Conn) {
        model.nodes[static_cast<std::size_t>(id)].initial = child;
      } else if (e.key == "initial") {
        diags.error(model.nodes[static_cast<std::size_t>(child)].fqn,
                    "'initial' must be a connector (rfsm.connector{}), not a state",
                    model.nodes[static_cast<std::size_t>(child)].where);
      }
      lua_pop(L, 1);
    }
    for (const Entry& e : transitions) {
      if (e.index != 0) {
        lua_rawgeti(L, idx, e.index);
      } else {
        lua_pushstring(L, e.key.c_str());
        lua_rawget(L, idx);
      }
      read_transition(-1, id,
                      e.index != 0 ? path + "[" + std::to_string(e.index) + "]" : path + "." + e.key);
      lua_pop(L, 1);
    }
    Node& n = model.nodes[static_cast<std::size_t>(id)];
    n.has_entry = refs->entry[static_cast<std::size_t>(id)] != LUA_NOREF;
    n.has_exit = refs->exit[static_cast<std::size_t>(id)] != LUA_NOREF;
    n.has_doo = refs->doo[static_cast<std::size_t>(id)] != LUA_NOREF;
  }

  void read_transition(int idx, NodeId owner, const std::string& path) {
    idx = lua_absindex(L, idx);
    Transition t;
    t.owner = owner;
    t.path = path;
    t.where = where_of(idx);
    RawTransition r;
    r.id = static_cast<TransitionId>(model.transitions.size());
    r.owner = owner;
    bool ok = true;
    for (auto [key, out] : {std::pair{"src", &r.src}, std::pair{"tgt", &r.tgt}}) {
      lua_pushstring(L, key);
      lua_rawget(L, idx);
      if (lua_type(L, -1) == LUA_TSTRING) {
        *out = lua_tostring(L, -1);
      } else if (lua_isnil(L, -1)) {
        diags.error(path, std::string("transition without '") + key + "'", t.where,
                    "rfsm.transition{src='a', tgt='b', events={'e_x'}}");
        ok = false;
      } else {
        diags.error(path + "." + key,
                    std::string("'") + key + "' must be a state name (a string), got a " +
                        luaL_typename(L, -1),
                    t.where);
        ok = false;
      }
      lua_pop(L, 1);
    }
    lua_pushliteral(L, "events");
    lua_rawget(L, idx);
    if (lua_type(L, -1) == LUA_TTABLE) {
      const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, -1));
      for (lua_Integer i = 1; i <= n; ++i) {
        lua_rawgeti(L, -1, i);
        if (lua_type(L, -1) == LUA_TSTRING) {
          r.events.emplace_back(lua_tostring(L, -1));
        } else {
          diags.error(path + ".events[" + std::to_string(i) + "]",
                      std::string("an event is a string, got a ") + luaL_typename(L, -1), t.where);
        }
        lua_pop(L, 1);
      }
    } else if (!lua_isnil(L, -1)) {
      diags.error(path + ".events",
                  std::string("'events' must be a table of strings, got a ") + luaL_typename(L, -1),
                  t.where, "events = {'e_x'}");
    }
    lua_pop(L, 1);
    lua_pushliteral(L, "pn");
    lua_rawget(L, idx);
    if (lua_isinteger(L, -1)) {
      t.pn = static_cast<int>(lua_tointeger(L, -1));
    } else if (!lua_isnil(L, -1)) {
      diags.error(path + ".pn",
                  std::string("'pn' (priority number) must be an integer, got a ") +
                      (lua_type(L, -1) == LUA_TNUMBER ? "fraction" : luaL_typename(L, -1)),
                  t.where);
    }
    lua_pop(L, 1);
    // Misspelled fields silently change a transition's meaning: say so.
    static const std::vector<std::string> fields{"src", "tgt", "events", "guard", "effect", "pn"};
    lua_pushnil(L);
    while (lua_next(L, idx) != 0) {
      if (lua_type(L, -2) == LUA_TSTRING) {
        const std::string key = lua_tostring(L, -2);
        if (!key.empty() && key[0] != '_' &&
            std::find(fields.begin(), fields.end(), key) == fields.end()) {
          std::string hint = key == "event" ? "did you mean 'events'?" : did_you_mean(key, fields);
          diags.warning(path + "." + key,
                        "unknown field '" + key + "' in a transition has no meaning", t.where,
                        std::move(hint));
        }
      }
      lua_pop(L, 1);
    }
    if (!ok) return;
    model.transitions.push_back(std::move(t));
    refs->trans_table.push_back(ref_value(idx));
    refs->guard.push_back(function_field(idx, "guard", path, model.transitions.back().where));
    refs->effect.push_back(function_field(idx, "effect", path, model.transitions.back().where));
    model.transitions.back().has_guard = refs->guard.back() != LUA_NOREF;
    model.transitions.back().has_effect = refs->effect.back() != LUA_NOREF;
    raw.push_back(std::move(r));
  }

  // --- resolution (no Lua) ---

  Node& node(NodeId id) { return model.nodes[static_cast<std::size_t>(id)]; }

  NodeId child_named(NodeId parent, std::string_view name) {
    for (NodeId c : node(parent).children) {
      if (node(c).name == name) return c;
    }
    return kNoNode;
  }

  std::vector<std::string> child_names(NodeId parent) {
    std::vector<std::string> out;
    for (NodeId c : node(parent).children) out.push_back(node(c).name);
    return out;
  }

  // rFSM's three forms: "name" (a child of the declaring state), ".a.b" (relative to it),
  // "root.a.b" or "a.b" (absolute).
  NodeId resolve(const std::string& text, NodeId owner, std::string& failure, std::string& hint) {
    std::vector<std::string> parts;
    NodeId at = owner;
    if (text.find('.') == std::string::npos) {
      parts.push_back(text);
    } else {
      std::size_t start = 0;
      if (text[0] == '.') {
        start = 1;
      } else {
        at = 0;
      }
      while (start <= text.size()) {
        const std::size_t dot = text.find('.', start);
        parts.push_back(text.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (dot == std::string::npos) break;
        start = dot + 1;
      }
      if (text[0] != '.' && !parts.empty() && parts[0] == "root") parts.erase(parts.begin());
    }
    for (const std::string& p : parts) {
      const NodeId next = p.empty() ? kNoNode : child_named(at, p);
      if (next == kNoNode) {
        failure = "no state '" + p + "' in " + node(at).fqn;
        const std::vector<std::string> names = child_names(at);
        hint = did_you_mean(p, names);
        if (hint.empty()) {
          // Maybe the right name at the wrong level, or a typo of a state elsewhere.
          std::vector<std::string> fqns, short_names;
          for (const Node& n : model.nodes) {
            if (n.parent == kNoNode) continue;
            if (n.name == p) {
              hint = "there is a '" + p + "' at " + n.fqn + "; write it as '" + n.fqn + "'";
              break;
            }
            fqns.push_back(n.fqn);
            short_names.push_back(n.name);
          }
          if (hint.empty()) {
            if (auto m = closest_match(p, short_names)) {
              const auto i = static_cast<std::size_t>(
                  std::find(short_names.begin(), short_names.end(), *m) - short_names.begin());
              hint = "did you mean '" + fqns[i] + "'?";
            }
          }
        }
        return kNoNode;
      }
      at = next;
    }
    return at;
  }

  void resolve_all() {
    // Sources first: `initial` is created when a transition starts from it.
    std::vector<bool> src_ok(raw.size(), false);
    std::vector<NodeId> unresolved_out;  // sources of transitions whose target is unknown
    for (std::size_t i = 0; i < raw.size(); ++i) {
      RawTransition& r = raw[i];
      Transition& t = model.transitions[static_cast<std::size_t>(r.id)];
      t.src_text = r.src;
      t.tgt_text = r.tgt;
      // As rFSM: only in a state that has sub-states (a leaf's table does not become composite).
      if (r.src == "initial" && node(r.owner).initial == kNoNode && node(r.owner).is_composite() &&
          child_named(r.owner, "initial") == kNoNode) {
        const NodeId c = static_cast<NodeId>(model.nodes.size());
        Node n;
        n.name = "initial";
        n.fqn = node(r.owner).fqn + ".initial";
        n.kind = NodeKind::Connector;
        n.parent = r.owner;
        n.depth = node(r.owner).depth + 1;
        n.implicit = true;
        n.where = t.where;
        model.nodes.push_back(std::move(n));
        node(r.owner).children.push_back(c);
        node(r.owner).initial = c;
        refs->node_table.push_back(LUA_NOREF);
        refs->entry.push_back(LUA_NOREF);
        refs->exit.push_back(LUA_NOREF);
        refs->doo.push_back(LUA_NOREF);
        refs->doo_thread.push_back(LUA_NOREF);
      }
      std::string failure, hint;
      t.src = resolve(r.src, r.owner, failure, hint);
      if (t.src == kNoNode) {
        diags.error(t.path + ".src", "unknown source state '" + r.src + "': " + failure, t.where,
                    hint);
      } else {
        src_ok[i] = true;
      }
    }
    for (std::size_t i = 0; i < raw.size(); ++i) {
      RawTransition& r = raw[i];
      Transition& t = model.transitions[static_cast<std::size_t>(r.id)];
      std::string failure, hint;
      t.written_tgt = resolve(r.tgt, r.owner, failure, hint);
      if (t.written_tgt == kNoNode) {
        if (src_ok[i]) unresolved_out.push_back(t.src);
        diags.error(t.path + ".tgt", "unknown target state '" + r.tgt + "': " + failure, t.where,
                    hint);
        continue;
      }
      t.tgt = t.written_tgt;
      if (node(t.tgt).is_composite()) t.tgt = node(t.tgt).initial;  // may be kNoNode: checked below
      for (std::string& e : r.events) {
        if (e == "e_done" && src_ok[i]) e = "e_done@" + node(t.src).fqn;
        t.events.push_back(model.intern_event(e));
      }
      if (src_ok[i]) node(t.src).out.push_back(r.id);
    }
    for (Node& n : model.nodes) {
      std::stable_sort(n.out.begin(), n.out.end(), [this](TransitionId a, TransitionId b) {
        return model.transitions[static_cast<std::size_t>(a)].pn >
               model.transitions[static_cast<std::size_t>(b)].pn;
      });
    }
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
      Node& n = model.nodes[i];
      if (n.is_leaf()) n.done_event = model.intern_event("e_done@" + n.fqn);
      if (n.is_composite() && n.has_doo) {
        std::string subs;
        for (NodeId c : n.children) {
          if (node(c).is_state()) subs += (subs.empty() ? "" : ", ") + node(c).name;
        }
        diags.error(n.fqn, "'doo' is not allowed in a composite state (" + n.fqn +
                               " has sub-states: " + subs + ")",
                    n.where, "move the doo into a leaf state inside it");
      }
    }
    // Where a composite must say where to start.
    std::vector<bool> reported(model.nodes.size(), false);
    auto first_child = [this](NodeId c) {
      for (NodeId k : node(c).children) {
        if (node(k).is_state()) return node(k).name;
      }
      return std::string("...");
    };
    if (node(0).initial == kNoNode) {
      reported[0] = true;
      diags.error("root", "the root state has no 'initial' connector: nothing says where the chart "
                          "starts",
                  node(0).where,
                  "add rfsm.transition{src='initial', tgt='" + first_child(0) + "'}");
    }
    for (const Transition& t : model.transitions) {
      if (t.written_tgt == kNoNode || t.tgt != kNoNode) continue;
      const auto c = static_cast<std::size_t>(t.written_tgt);
      if (reported[c]) continue;
      reported[c] = true;
      diags.error(node(t.written_tgt).fqn,
                  "composite state has no 'initial' connector, but the transition at " +
                      t.where.file + ":" + std::to_string(t.where.line) + " enters it",
                  node(t.written_tgt).where,
                  "add rfsm.transition{src='initial', tgt='" + first_child(t.written_tgt) +
                      "'} inside " + node(t.written_tgt).fqn + ", or target one of its sub-states");
    }
    for (Node& n : model.nodes) {
      if (n.is_composite() && n.initial != kNoNode && node(n.initial).out.empty() &&
          std::find(unresolved_out.begin(), unresolved_out.end(), n.initial) == unresolved_out.end()) {
        diags.error(n.fqn + ".initial",
                    "the 'initial' connector has no outgoing transition: entering " + n.fqn +
                        " would stop there",
                    node(n.initial).where,
                    "add rfsm.transition{src='initial', tgt='" + first_child(
                        static_cast<NodeId>(&n - model.nodes.data())) + "'}");
      }
    }
  }
};

struct LoadCall {
  Loader* loader;
};

// Runs the table walk inside a protected call: an out-of-memory error in there cannot crash.
int walk_protected(lua_State* L) {
  auto* lc = static_cast<LoadCall*>(lua_touserdata(L, 2));
  Loader& ld = *lc->loader;
  ld.seen.insert(lua_topointer(L, 1));
  const NodeId root = ld.add_node(1, "root", kNoNode, NodeKind::State);
  ld.walk_state(1, root);
  // itasc's one addition (rFSM ignores it): events other levels or the host send to this chart.
  lua_pushliteral(L, "external_events");
  lua_rawget(L, 1);
  if (lua_type(L, -1) == LUA_TTABLE) {
    const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, -1));
    for (lua_Integer i = 1; i <= n; ++i) {
      lua_rawgeti(L, -1, i);
      if (lua_type(L, -1) == LUA_TSTRING) {
        ld.model.external_events.emplace_back(lua_tostring(L, -1));
      } else {
        ld.diags.error("root.external_events[" + std::to_string(i) + "]",
                       std::string("an event is a string, got a ") + luaL_typename(L, -1),
                       ld.model.nodes[0].where);
      }
      lua_pop(L, 1);
    }
  } else if (!lua_isnil(L, -1)) {
    ld.diags.error("root.external_events",
                   std::string("'external_events' must be a table of strings, got a ") +
                       luaL_typename(L, -1),
                   ld.model.nodes[0].where);
  }
  lua_pop(L, 1);
  return 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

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
  for (const Ctor& c : {Ctor{"state", kStateMt, "rfsm.state"}, Ctor{"simple_state", kStateMt, "rfsm.state"},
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

// Defined in check.cpp.
void check_model(const ChartModel& model, const std::vector<std::string>& known_events,
                 bool warn_unraised, Diagnostics& diags);
std::vector<std::string> scan_raised_events(const std::vector<std::string>& files);

std::unique_ptr<Chart> FsmHost::load(const std::string& path, Diagnostics& diags,
                                     const ChartLoadOptions& options) {
  lua_State* L = sandbox_->state();
  const int top = lua_gettop(L);
  const std::size_t files_before = sandbox_->loaded_files().size();
  if (sandbox_->run_file(path, 1, diags, "") != dsl::RunStatus::Ok) {
    lua_settop(L, top);
    return nullptr;
  }
  if (kind_of(L, -1) != ObjKind::State) {
    const char* got = lua_type(L, -1) == LUA_TTABLE ? "a plain table (not made by rfsm.state)"
                                                    : luaL_typename(L, -1);
    diags.error("", std::string("an FSM file must return its root state, got ") + got,
                SourceRegion{path, 0, 0}, "end the file with: return rfsm.state{ ... }");
    lua_settop(L, top);
    return nullptr;
  }
  Loader ld;
  ld.L = L;
  ld.file = path;
  ld.model.file = path;
  ld.refs->L = L;
  LoadCall lc{&ld};
  lua_pushcfunction(L, walk_protected);
  lua_pushvalue(L, -2);
  lua_pushlightuserdata(L, &lc);
  if (sandbox_->call_protected(2, 0, "root", diags) != dsl::RunStatus::Ok) {
    detail::release_refs(*ld.refs);
    lua_settop(L, top);
    return nullptr;
  }
  ld.model.intern_event("e_init_fsm");
  ld.resolve_all();
  // The root table identifies the chart to rfsm.send_events(fsm, ...).
  ld.refs->root_table = ld.refs->node_table.empty() ? LUA_NOREF : ld.refs->node_table[0];
  lua_settop(L, top);

  std::vector<std::string> files(sandbox_->loaded_files().begin() +
                                     static_cast<std::ptrdiff_t>(files_before),
                                 sandbox_->loaded_files().end());
  ld.model.raised_events = scan_raised_events(files);
  const bool resolved = !ld.diags.has_errors();
  diags.append(ld.diags);
  if (resolved) {
    std::vector<std::string> known = declared_;
    known.insert(known.end(), options.external_events.begin(), options.external_events.end());
    Diagnostics checks;
    check_model(ld.model, known, options.warn_unraised_events, checks);
    diags.append(checks);
    if (checks.has_errors()) {
      detail::release_refs(*ld.refs);
      return nullptr;
    }
  } else {
    detail::release_refs(*ld.refs);
    return nullptr;
  }
  // Per-action model paths, built once so that stepping never formats strings.
  Chart::LuaRefs& r = *ld.refs;
  for (const Node& n : ld.model.nodes) {
    r.entry_what.push_back(n.fqn + ".entry");
    r.exit_what.push_back(n.fqn + ".exit");
    r.doo_what.push_back(n.fqn + ".doo");
  }
  for (const Transition& t : ld.model.transitions) {
    r.guard_what.push_back(t.path + ".guard");
    r.effect_what.push_back(t.path + ".effect");
  }
  std::unique_ptr<Chart> chart = ChartAccess::make(*this, std::move(ld.model), std::move(ld.refs));
  lua_getfield(L, LUA_REGISTRYINDEX, kCharts);
  lua_rawgeti(L, LUA_REGISTRYINDEX, ChartAccess::refs(*chart).root_table);
  lua_pushlightuserdata(L, chart.get());
  lua_rawset(L, -3);
  lua_pop(L, 1);
  return chart;
}

bool check_file(const std::string& path, Diagnostics& diags, const ChartLoadOptions& options) {
  FsmHost host(parent_dir(path).empty() ? "." : parent_dir(path));
  const std::size_t before = diags.count(Severity::Error);
  const std::unique_ptr<Chart> chart = host.load(path, diags, options);
  return chart != nullptr && diags.count(Severity::Error) == before;
}

// ---------------------------------------------------------------------------------------------
// Calls from the engine into Lua. Every call goes through Sandbox::call_protected: a fresh
// instruction budget, and an error becomes a diagnostic, never a crash.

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
// Builds the events table inside the protected call (it allocates), then calls fn.
int call_with_events(lua_State* L) {
  const int nargs = static_cast<int>(lua_tointeger(L, -1));
  const auto* chart = static_cast<const Chart*>(lua_touserdata(L, -2));
  const auto* events = static_cast<const std::span<const EventId>*>(lua_touserdata(L, -3));
  lua_pop(L, 3);
  lua_createtable(L, static_cast<int>(events->size()), 0);
  int i = 1;
  for (EventId e : *events) {
    const std::string& name = chart->model().event_name(e);
    lua_pushlstring(L, name.data(), name.size());
    lua_rawseti(L, -2, i++);
  }
  lua_call(L, nargs + 1, 1);
  return 1;
}

struct ResumeCtx {
  Chart::LuaRefs* refs;
  NodeId state;
  DooResult result = DooResult::Failed;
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
  dsl::note_error_position(co);  // the line in the coroutine, while its stack is still there
  lua_xmove(co, L, 1);  // the error object
  return lua_error(L);
}

}  // namespace

bool call_state_action(Chart& chart, NodeId s, bool entry, Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(s);
  const int fn = entry ? r.entry[i] : r.exit[i];
  if (fn == LUA_NOREF) return true;
  lua_State* L = r.L;
  if (lua_checkstack(L, 12) == 0) {
    diags.error("root", "no Lua stack left to call an action");
    return false;
  }
  CurrentChart cc(chart.host(), &chart);
  push_ref(L, fn);
  push_ref(L, r.root_table);
  push_ref(L, r.node_table[i]);
  if (entry) {
    lua_pushliteral(L, "entry");
  } else {
    lua_pushliteral(L, "exit");
  }
  return chart.host().sandbox().call_protected(3, 0, entry ? r.entry_what[i] : r.exit_what[i],
                                               diags) == dsl::RunStatus::Ok;
}

bool call_effect(Chart& chart, TransitionId t, std::span<const EventId> events, Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(t);
  if (r.effect[i] == LUA_NOREF) return true;
  lua_State* L = r.L;
  if (lua_checkstack(L, 12) == 0) {
    diags.error("root", "no Lua stack left to call an action");
    return false;
  }
  CurrentChart cc(chart.host(), &chart);
  lua_pushcfunction(L, call_with_events);
  push_ref(L, r.effect[i]);
  push_ref(L, r.root_table);
  push_ref(L, r.trans_table[i]);
  lua_pushliteral(L, "effect");
  lua_pushlightuserdata(L, &events);
  lua_pushlightuserdata(L, &chart);
  lua_pushinteger(L, 3);
  return chart.host().sandbox().call_protected(7, 0, r.effect_what[i], diags) ==
         dsl::RunStatus::Ok;
}

CallResult call_guard(Chart& chart, TransitionId t, std::span<const EventId> events,
                      Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  const auto i = static_cast<std::size_t>(t);
  if (r.guard[i] == LUA_NOREF) return CallResult::True;
  lua_State* L = r.L;
  if (lua_checkstack(L, 12) == 0) {
    diags.error("root", "no Lua stack left to call an action");
    return CallResult::Failed;
  }
  CurrentChart cc(chart.host(), &chart);
  lua_pushcfunction(L, call_with_events);
  push_ref(L, r.guard[i]);
  push_ref(L, r.trans_table[i]);
  lua_pushlightuserdata(L, &events);
  lua_pushlightuserdata(L, &chart);
  lua_pushinteger(L, 1);
  if (chart.host().sandbox().call_protected(5, 1, r.guard_what[i], diags) != dsl::RunStatus::Ok) {
    return CallResult::Failed;
  }
  // rFSM: only `false` disables; a guard that returns nothing lets the transition pass.
  const bool disabled = lua_isboolean(L, -1) && lua_toboolean(L, -1) == 0;
  lua_pop(L, 1);
  return disabled ? CallResult::False : CallResult::True;
}

DooResult resume_doo(Chart& chart, NodeId s, Diagnostics& diags) {
  Chart::LuaRefs& r = ChartAccess::refs(chart);
  lua_State* L = r.L;
  if (lua_checkstack(L, 12) == 0) {
    diags.error("root", "no Lua stack left to call an action");
    return DooResult::Failed;
  }
  CurrentChart cc(chart.host(), &chart);
  ResumeCtx ctx{&r, s};
  lua_pushcfunction(L, resume_protected);
  lua_pushlightuserdata(L, &ctx);
  if (chart.host().sandbox().call_protected(1, 0, r.doo_what[static_cast<std::size_t>(s)], diags) !=
      dsl::RunStatus::Ok) {
    release_doo(chart, s);
    return DooResult::Failed;
  }
  if (ctx.result == DooResult::Finished) release_doo(chart, s);
  return ctx.result;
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
  for (auto* v : {&r.node_table, &r.entry, &r.exit, &r.doo, &r.doo_thread, &r.trans_table,
                  &r.guard, &r.effect}) {
    for (int& ref : *v) {
      if (ref != LUA_NOREF) luaL_unref(r.L, LUA_REGISTRYINDEX, ref);
      ref = LUA_NOREF;
    }
  }
  r.root_table = LUA_NOREF;  // it is node_table[0]
}

}  // namespace detail
}  // namespace itasc::fsm
