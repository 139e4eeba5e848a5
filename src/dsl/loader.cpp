#include "itasc/dsl/loader.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <map>
#include <memory>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include <lua.hpp>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"
#include "source_map.hpp"

namespace itasc::dsl {
namespace {

// Where one constructor call happened, keyed by the table it returned.
struct Origin {
  std::string cls;     // "iTASC" for both iTASC and iTaSC
  std::string global;  // the name written in the source ("iTaSC")
  std::string file;
  int line = 0;
  int occurrence = 0;  // how many calls of `global` on this line came before
};

struct Recorder {
  std::unordered_map<const void*, Origin> origins;
  std::map<std::tuple<std::string, int, std::string>, int> calls_per_line;
};

struct ConstructorName {
  const char* global;
  const char* cls;
};
constexpr ConstructorName kConstructors[] = {
    {"Application", "Application"}, {"iTASC", "iTASC"},
    {"iTaSC", "iTASC"},             {"tasks", "tasks"},
    {"Task", "Task"},               {"Robot", "Robot"},
    {"Object", "Object"},           {"SceneElement", "SceneElement"},
    {"Frame", "Frame"},             {"Rotation", "Rotation"},
    {"Vector", "Vector"},           {"TaskSetting", "TaskSetting"},
    {"Solver", "Solver"},           {"VKC", "VKC"},
    {"CC", "CC"},                   {"FSM", "FSM"},
    {"SetpointGenerator", "SetpointGenerator"}, {"Driver", "Driver"},
    {"External", "External"},
};

// The constructor: records class and call site and returns its table. Lua errors unwind with
// longjmp, so every Lua call that may fail happens before any C++ object is alive here.
int construct(lua_State* L) {
  if (lua_gettop(L) != 1 || !lua_istable(L, 1)) {
    const char* g = lua_tostring(L, lua_upvalueindex(3));
    return luaL_error(L, "%s expects a table: write %s{...}", g, g);
  }
  // Keep the table alive so that its address stays its identity until the tree is copied out.
  const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L, lua_upvalueindex(4)));
  lua_pushvalue(L, 1);
  lua_rawseti(L, lua_upvalueindex(4), n + 1);
  lua_Debug ar{};
  const bool have_caller = lua_getstack(L, 1, &ar) != 0 && lua_getinfo(L, "Sl", &ar) != 0;
  auto* rec = static_cast<Recorder*>(lua_touserdata(L, lua_upvalueindex(1)));
  {
    Origin o;
    o.cls = lua_tostring(L, lua_upvalueindex(2));
    o.global = lua_tostring(L, lua_upvalueindex(3));
    if (const std::string_view file = have_caller ? chunk_file(L, ar.source) : std::string_view();
        !file.empty()) {
      o.file = file;
      o.line = ar.currentline;
      o.occurrence = rec->calls_per_line[{o.file, o.line, o.global}]++;
    }
    rec->origins[lua_topointer(L, 1)] = std::move(o);
  }
  lua_settop(L, 1);
  return 1;
}

bool located(const SourceRegion& r) { return r.known() && r.line > 0; }

class Converter {
 public:
  Converter(lua_State* L, const Recorder& rec, Diagnostics& diags)
      : L_(L), rec_(rec), diags_(diags) {}

  bool failed() const { return failed_; }

  Value convert(int idx, int depth) { return convert(idx, depth, SourceRegion{}); }

  // A file that returns a plain table (a driver file): its fields get the positions of the
  // table written after the last `return`, as a constructor's do.
  void locate_returned(Value& v, const std::string& file) {
    detail::SourceMap* map = map_of(file);
    if (map == nullptr || !v.is_table() || !v.cls.empty()) return;
    int line = 0, col = 0;
    const int g = map->find_return_table(&line, &col);
    if (g < 0) return;
    v.where = {file, line, col};
    apply(*map, v, map->group(g), file);
  }

  // `outer`: the nearest enclosing constructor call, for messages about plain tables.
  Value convert(int idx, int depth, const SourceRegion& outer) {
    idx = lua_absindex(L_, idx);
    Value v;
    // Counted as copied: a table shared many times is copied as often, so a small Lua state can
    // stand for a huge tree.
    if (++nodes_ > kMaxNodes) {
      fail("the model has more than " + std::to_string(kMaxNodes) + " values", outer,
           "a model is a few hundred values; is a table shared in many places?");
      return v;
    }
    switch (lua_type(L_, idx)) {
      case LUA_TNIL: v.kind = ValueKind::Nil; break;
      case LUA_TBOOLEAN:
        v.kind = ValueKind::Boolean;
        v.boolean = lua_toboolean(L_, idx) != 0;
        break;
      case LUA_TNUMBER:
        v.kind = ValueKind::Number;
        v.integer = lua_isinteger(L_, idx) != 0;
        v.number = v.integer ? static_cast<double>(lua_tointeger(L_, idx)) : lua_tonumber(L_, idx);
        break;
      case LUA_TSTRING: {
        std::size_t len = 0;
        const char* s = lua_tolstring(L_, idx, &len);
        v.kind = ValueKind::String;
        v.string.assign(s, len);
        break;
      }
      case LUA_TTABLE: convert_table(idx, depth, outer, v); break;
      case LUA_TFUNCTION: v.kind = ValueKind::Function; break;
      default: v.kind = ValueKind::Other; break;
    }
    return v;
  }

 private:
  void fail(const std::string& message, const SourceRegion& where, std::string help = {}) {
    if (!failed_) diags_.error("app", message, where, std::move(help));
    failed_ = true;
  }

  void convert_table(int idx, int depth, const SourceRegion& outer, Value& v) {
    v.kind = ValueKind::Table;
    const void* self = lua_topointer(L_, idx);
    const Origin* origin = nullptr;
    if (auto it = rec_.origins.find(self); it != rec_.origins.end()) {
      origin = &it->second;
      v.cls = origin->cls;
      if (!origin->file.empty()) v.where = {origin->file, origin->line, 0};
    }
    if (failed_) return;
    const SourceRegion here = located(v.where) ? v.where : outer;
    if (on_path_.count(self) != 0) {
      fail("the model contains a table that contains itself", here,
           "a model is a tree: build each table once, or copy it");
      return;
    }
    if (depth > kMaxDepth || lua_checkstack(L_, 8) == 0) {
      fail("the model is nested too deeply (more than " + std::to_string(kMaxDepth) + " levels)",
           here);
      return;
    }
    on_path_.insert(self);
    const lua_Integer n = static_cast<lua_Integer>(lua_rawlen(L_, idx));
    for (lua_Integer i = 1; i <= n && !failed_; ++i) {
      lua_rawgeti(L_, idx, i);
      v.array.push_back(convert(-1, depth + 1, here));
      lua_pop(L_, 1);
    }
    lua_pushnil(L_);
    while (!failed_ && lua_next(L_, idx) != 0) {
      std::string key;
      bool skip = false;
      switch (lua_type(L_, -2)) {
        case LUA_TSTRING: {
          std::size_t len = 0;
          const char* s = lua_tolstring(L_, -2, &len);
          key.assign(s, len);
          break;
        }
        case LUA_TNUMBER:
          if (lua_isinteger(L_, -2) && lua_tointeger(L_, -2) >= 1 && lua_tointeger(L_, -2) <= n) {
            skip = true;
          } else {
            key = "[" +
                  format_number(lua_tonumber(L_, -2), lua_isinteger(L_, -2) != 0) + "]";
          }
          break;
        case LUA_TBOOLEAN: key = lua_toboolean(L_, -2) ? "[true]" : "[false]"; break;
        default: key = std::string("[") + lua_typename(L_, lua_type(L_, -2)) + "]"; break;
      }
      if (!skip) v.fields.push_back(Field{std::move(key), {}, convert(-1, depth + 1, here)});
      lua_pop(L_, 1);
    }
    if (failed_) lua_settop(L_, idx);
    on_path_.erase(self);
    std::sort(v.fields.begin(), v.fields.end(),
              [](const Field& a, const Field& b) { return a.key < b.key; });
    if (origin != nullptr && !origin->file.empty()) locate(v, *origin);
  }

  detail::SourceMap* map_of(const std::string& file) {
    auto it = maps_.find(file);
    if (it == maps_.end()) {
      std::unique_ptr<detail::SourceMap> m;
      // The text Lua ran, not what the file holds now.
      if (auto text = remembered_text(file)) m = std::make_unique<detail::SourceMap>(*text);
      it = maps_.emplace(file, std::move(m)).first;
    }
    return it->second.get();
  }

  void locate(Value& v, const Origin& o) {
    detail::SourceMap* map = map_of(o.file);
    if (map == nullptr) return;
    int col = 0;
    const int g = map->find_call(o.global, o.line, o.occurrence, &col);
    if (g < 0) return;
    v.where.column = col;
    apply(*map, v, map->group(g), o.file);
  }

  // Gives the fields and entries of `v` the positions of the matching items of its constructor
  // text; plain tables written inline get theirs recursively.
  static void apply(detail::SourceMap& map, Value& v, const detail::Group& g,
                    const std::string& file) {
    auto place = [&](Value& child, const detail::Item& item) {
      if (!child.cls.empty()) return;  // a constructed table knows its own call site
      child.where = {file, item.value_line, item.value_col};
      if (child.is_table() && item.group >= 0) apply(map, child, map.group(item.group), file);
    };
    for (Field& f : v.fields) {
      if (const detail::Item* item = g.keyed(f.key)) {
        f.where = {file, item->key_line, item->key_col};
        place(f.value, *item);
      }
    }
    for (std::size_t i = 0; i < v.array.size(); ++i) {
      if (const detail::Item* item = g.positional(i)) place(v.array[i], *item);
    }
    std::stable_sort(v.fields.begin(), v.fields.end(), [](const Field& a, const Field& b) {
      const auto key = [](const Field& f) {
        return located(f.where) ? std::pair{f.where.line, f.where.column}
                                : std::pair{INT_MAX, INT_MAX};
      };
      return key(a) < key(b);
    });
  }

  static constexpr int kMaxDepth = 200;
  static constexpr std::size_t kMaxNodes = 200'000;

  lua_State* L_;
  const Recorder& rec_;
  Diagnostics& diags_;
  bool failed_ = false;
  std::size_t nodes_ = 0;
  std::unordered_set<const void*> on_path_;
  std::unordered_map<std::string, std::unique_ptr<detail::SourceMap>> maps_;
};

// Nodes the source text did not place inherit the nearest enclosing location.
void inherit(Value& v, const SourceRegion& outer) {
  if (!located(v.where)) v.where = outer;
  for (Field& f : v.fields) {
    if (!located(f.where)) f.where = v.where;
    inherit(f.value, f.where);
  }
  for (Value& e : v.array) inherit(e, v.where);
}

// The paper's own listings lose commas at line ends; Lua then complains about the next line.
std::string syntax_hint(const Diagnostic& d) {
  if (d.message.find("expected") == std::string::npos || d.message.find("near") == std::string::npos ||
      d.where.line <= 1) {
    return "";
  }
  for (int line = d.where.line - 1; line >= 1; --line) {
    const auto text = source_line(d.where.file, line);
    if (!text) return "";
    std::string t = *text;
    if (const auto comment = t.find("--"); comment != std::string::npos) t.erase(comment);
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
    if (t.empty()) continue;
    const char last = t.back();
    if (last == ',' || last == ';' || last == '{' || last == '(' || last == '=') return "";
    return "is a ',' missing at the end of line " + std::to_string(line) + "?";
  }
  return "";
}

void install_constructors(lua_State* L, Recorder* rec) {
  lua_newtable(L);  // the anchor list shared by all constructors
  const int anchors = lua_gettop(L);
  for (const ConstructorName& c : kConstructors) {
    lua_pushlightuserdata(L, rec);
    lua_pushstring(L, c.cls);
    lua_pushstring(L, c.global);
    lua_pushvalue(L, anchors);
    lua_pushcclosure(L, construct, 4);
    lua_setglobal(L, c.global);
  }
  lua_pop(L, 1);
}

}  // namespace

const std::vector<std::string>& constructor_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ConstructorName& c : kConstructors) out.emplace_back(c.global);
    return out;
  }();
  return names;
}

std::optional<LoadResult> load_model(const std::string& path, const LoadOptions& options,
                                     Diagnostics& diags) {
  {
    const FileText file = read_text_file(path);
    if (!file.ok()) {
      diags.error("",
                  file.status == FileStatus::NotFound ? "cannot read model file " + path
                                                      : "cannot read model file: " + file.message,
                  {});
      return std::nullopt;
    }
  }
  Sandbox sandbox(parent_dir(path), options.limits);
  for (const std::string& root : options.extra_roots) sandbox.add_root(root);
  lua_State* L = sandbox.state();
  Recorder rec;
  // Installing eight-odd closures cannot exceed any sane memory limit; protect it anyway.
  lua_pushcfunction(L, [](lua_State* S) -> int {
    install_constructors(S, static_cast<Recorder*>(lua_touserdata(S, 1)));
    return 0;
  });
  lua_pushlightuserdata(L, &rec);
  if (sandbox.call_protected(1, 0, "app", diags) != RunStatus::Ok) return std::nullopt;

  const int base = lua_gettop(L);
  {
    Diagnostics run;
    const RunStatus st = sandbox.run_file(path, 1, run, "app");
    if (st != RunStatus::Ok) {
      for (Diagnostic d : run.items()) {
        if (st == RunStatus::SyntaxError && d.help.empty()) d.help = syntax_hint(d);
        diags.add(std::move(d));
      }
      return std::nullopt;
    }
  }
  LoadResult result;
  result.files = sandbox.loaded_files();
  if (!lua_istable(L, -1)) {
    diags.error("app",
                std::string("the model file returns ") +
                    (lua_isnil(L, -1) ? "nothing" : std::string("a ") + luaL_typename(L, -1)) +
                    ", not an Application",
                {path, 0, 0}, "end the model file with `return Application{...}`");
    lua_settop(L, base);
    return std::nullopt;
  }
  Converter conv(L, rec, diags);
  result.root = conv.convert(-1, 0);
  lua_settop(L, base);
  if (conv.failed()) return std::nullopt;
  conv.locate_returned(result.root, path);
  inherit(result.root, SourceRegion{path, 0, 0});
  return result;
}

}  // namespace itasc::dsl
