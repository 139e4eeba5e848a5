// The table walker: turns the tables an rFSM file returns into a ChartModel (raw access only,
// so no user metamethod runs) and the registry references of its functions, then hands the
// names to the resolver (resolve.cpp) and the model to the checks (check.cpp). FsmHost::load.
#include <lua.hpp>

#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unordered_set>

#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/fsm/host.hpp"
#include "lua_glue.hpp"
#include "resolve.hpp"

namespace itasc::fsm {

namespace {

using detail::kCharts;
using detail::kind_of;
using detail::kSrcFile;
using detail::kSrcLine;
using detail::ObjKind;
using detail::RawTransition;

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

  // A function field, or LUA_NOREF; anything else is an error. A function becomes an action of
  // the model (`action`: its index) with the lines Lua recorded for it, when its chunk is a file
  // the sandbox loaded; else it is placed at `w`, the line of its state or transition.
  int function_field(int idx, const char* key, const std::string& path, const SourceRegion& w,
                     int& action) {
    action = -1;
    lua_pushstring(L, key);
    lua_rawget(L, idx);
    int r = LUA_NOREF;
    if (lua_type(L, -1) == LUA_TFUNCTION) {
      ActionSource a;
      a.path = path + "." + key;
      a.where = w;
      lua_Debug ar;
      lua_pushvalue(L, -1);
      if (lua_getinfo(L, ">S", &ar) != 0 && ar.linedefined > 0) {
        const std::string_view f = dsl::chunk_file(L, ar.source);
        if (!f.empty()) {
          a.where = SourceRegion{std::string(f), ar.linedefined, 0};
          a.last_line = ar.lastlinedefined;
        }
      }
      action = static_cast<int>(model.actions.size());
      model.actions.push_back(std::move(a));
      r = luaL_ref(L, LUA_REGISTRYINDEX);
      return r;
    }
    if (!lua_isnil(L, -1)) {
      diags.error(path + "." + key,
                  std::string("'") + key + "' must be a function, got a " + luaL_typename(L, -1),
                  w);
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
    for (auto* v : {&refs->entry_action, &refs->exit_action, &refs->doo_action}) v->push_back(-1);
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
    const auto i = static_cast<std::size_t>(id);
    refs->entry[i] = function_field(idx, "entry", path, w, refs->entry_action[i]);
    refs->exit[i] = function_field(idx, "exit", path, w, refs->exit_action[i]);
    refs->doo[i] = function_field(idx, "doo", path, w, refs->doo_action[i]);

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
          diags.error(
              path + "[" + std::to_string(e.index) + "]",
              std::string("a ") + (e.kind == ObjKind::State ? "state" : "connector") +
                  " needs a name: write it as a dict entry (name = rfsm.state{...}), not as "
                  "array entry #" +
                  std::to_string(e.index),
              where_of(-1));
        } else {
          diags.error(path + "[" + std::to_string(e.index) + "]",
                      "illegal array entry #" + std::to_string(e.index) +
                          ": not a transition (got a " + luaL_typename(L, -1) + ")",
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
    std::sort(transitions.begin(), transitions.end(), [](const Entry& a, const Entry& b) {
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
      const NodeId child =
          add_node(-1, e.key, id, e.kind == ObjKind::State ? NodeKind::State : NodeKind::Connector);
      if (e.kind == ObjKind::State &&
          model.nodes[static_cast<std::size_t>(child)].depth < kMaxDepth) {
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
      read_transition(
          -1, id, e.index != 0 ? path + "[" + std::to_string(e.index) + "]" : path + "." + e.key);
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
    const SourceRegion tw = model.transitions.back().where;
    refs->guard_action.push_back(-1);
    refs->effect_action.push_back(-1);
    refs->guard.push_back(function_field(idx, "guard", path, tw, refs->guard_action.back()));
    refs->effect.push_back(function_field(idx, "effect", path, tw, refs->effect_action.back()));
    model.transitions.back().has_guard = refs->guard.back() != LUA_NOREF;
    model.transitions.back().has_effect = refs->effect.back() != LUA_NOREF;
    raw.push_back(std::move(r));
  }

  // Names to node ids (resolve.cpp); the connectors it creates get empty reference slots.
  void resolve() {
    detail::resolve_chart(model, raw, diags);
    for (std::size_t i = refs->node_table.size(); i < model.nodes.size(); ++i) {
      for (auto* v :
           {&refs->node_table, &refs->entry, &refs->exit, &refs->doo, &refs->doo_thread}) {
        v->push_back(LUA_NOREF);
      }
      for (auto* v : {&refs->entry_action, &refs->exit_action, &refs->doo_action}) v->push_back(-1);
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
    ld.diags.error(
        "root.external_events",
        std::string("'external_events' must be a table of strings, got a ") + luaL_typename(L, -1),
        ld.model.nodes[0].where);
  }
  lua_pop(L, 1);
  return 0;
}

}  // namespace

// Defined in check.cpp.
void check_model(const ChartModel& model, const std::vector<std::string>& known_events,
                 bool warn_unraised, Diagnostics& diags);
std::vector<std::string> scan_raised_events(const std::vector<std::string>& files,
                                            std::vector<RaiseSite>* sites,
                                            std::vector<HostCallSite>* calls);

namespace {
// Where a file that returns no root state should have: its last `return`, else its last line
// (the loader read the file itself; no position a script chose).
SourceRegion return_line(const std::string& path) {
  SourceRegion w{path, 1, 0};
  const auto text = read_file(path);
  if (!text) return w;
  int line = 0, last_text = 0, last_return = 0;
  std::size_t start = 0;
  while (start <= text->size()) {
    const std::size_t nl = text->find('\n', start);
    const std::string_view l(text->data() + start,
                             (nl == std::string::npos ? text->size() : nl) - start);
    ++line;
    const std::size_t b = l.find_first_not_of(" \t\r");
    if (b != std::string_view::npos) {
      last_text = line;
      if (l.substr(b).rfind("return", 0) == 0) last_return = line;
    }
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  w.line = last_return > 0 ? last_return : std::max(1, last_text);
  return w;
}
}  // namespace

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
                return_line(path), "end the file with: return rfsm.state{ ... }");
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
  const SourceRegion root_where = ld.where_of(-2);  // the root, below the light userdata
  Diagnostics walk;
  if (sandbox_->call_protected(2, 0, "root", walk) != dsl::RunStatus::Ok) {
    // Out of memory while walking: at the root state's line when Lua gave none.
    for (Diagnostic d : walk.items()) {
      if (d.where.line <= 0) d.where = root_where;
      diags.add(std::move(d));
    }
    detail::release_refs(*ld.refs);
    lua_settop(L, top);
    return nullptr;
  }
  ld.model.intern_event("e_init_fsm");
  ld.resolve();
  // The root table identifies the chart to rfsm.send_events(fsm, ...).
  ld.refs->root_table = ld.refs->node_table.empty() ? LUA_NOREF : ld.refs->node_table[0];
  lua_settop(L, top);

  std::vector<std::string> files(
      sandbox_->loaded_files().begin() + static_cast<std::ptrdiff_t>(files_before),
      sandbox_->loaded_files().end());
  ld.model.raised_events = scan_raised_events(files, &ld.model.raise_sites, &ld.model.host_calls);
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
  std::unique_ptr<Chart> chart = ChartAccess::make(*this, std::move(ld.model), std::move(ld.refs));
  detail::cache_event_names(*chart);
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

ChartTextResult run_chart_text(std::string_view text, std::span<const std::string> events,
                               Diagnostics& diags, const dsl::SandboxLimits& limits) noexcept {
  ChartTextResult out;
  std::error_code ec;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
  std::string pattern =
      ((ec ? std::filesystem::path("/tmp") : tmp) / "itasc-chart-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    diags.error("", "cannot create a temporary folder for the chart text");
    return out;
  }
  const std::string dir = pattern;
  try {
    const std::string path = dir + "/chart.lua";
    {
      std::ofstream f(path, std::ios::binary);
      f.write(text.data(), static_cast<std::streamsize>(text.size()));
      if (!f) diags.error("", "cannot write the chart text to " + path);
    }
    if (!diags.has_errors()) {
      FsmHost host(dir, limits);
      EventBus bus;
      bus.install(host);
      ChartLoadOptions options;
      options.external_events.assign(events.begin(), events.end());
      std::unique_ptr<Chart> chart = host.load(path, diags, options);
      if (chart != nullptr) {
        out.loaded = true;
        bus.attach(*chart, ChartLevel::Application, "application");
        auto worst = [&out](const StepResult& r) {
          out.steps += r.steps;
          if (r.status != StepStatus::Idle && r.status != StepStatus::Busy) out.status = r.status;
        };
        worst(chart->run());
        for (const std::string& e : events) {
          chart->send_event(e);
          worst(chart->run());
        }
        out.active = chart->active_fqns();
        diags.append(chart->take_diagnostics());
        bus.detach(*chart);
      }
    }
  } catch (const std::exception& e) {
    diags.error("", std::string("run_chart_text: ") + e.what());
  }
  std::filesystem::remove_all(dir, ec);
  return out;
}

}  // namespace itasc::fsm
