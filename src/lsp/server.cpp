// The server: JSON-RPC dispatch, the open documents, and the checks. A document belongs to an
// application (the model file that returns Application{...}: itself, or one in its folder); every
// change re-checks that application with `itasc::load`, the open buffers standing in for their
// files, and publishes the diagnostics of every file of it (and empty lists for files that no
// longer have any, so stale squiggles disappear).
#include "itasc/lsp/server.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/files.hpp"
#include "itasc/fsm/host.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/load.hpp"
#include "itasc/runtime/properties.hpp"
#include "itasc/runtime/registry.hpp"
#include "knowledge.hpp"
#include "text.hpp"

namespace itasc::lsp {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// JSON-RPC error codes of the protocol.
constexpr int kParseError = -32700;
constexpr int kInvalidRequest = -32600;
constexpr int kMethodNotFound = -32601;
constexpr int kInternalError = -32603;
constexpr int kServerNotInitialized = -32002;

std::string path_of_uri(const std::string& uri) {
  if (uri.rfind("file://", 0) != 0) return uri;
  std::string p = uri.substr(7);
  std::string out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] == '%' && i + 2 < p.size() && std::isxdigit(static_cast<unsigned char>(p[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(p[i + 2]))) {
      out += static_cast<char>(std::stoi(p.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += p[i];
    }
  }
  return out;
}

std::string uri_of_path(const std::string& path) {
  std::string out = "file://";
  for (unsigned char c : path) {
    if (std::isalnum(c) != 0 ||
        std::string_view("/-_.~").find(static_cast<char>(c)) != std::string_view::npos) {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

std::string normal(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? path : p.string();
}

json position_json(Position p) { return {{"line", p.line}, {"character", p.character}}; }
json range_json(Range r) {
  return {{"start", position_json(r.start)}, {"end", position_json(r.end)}};
}

// Small scanners instead of std::regex: libstdc++'s regex takes seconds on a buffer of megabytes
// and recurses once per character (a stack overflow on a huge buffer).
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }
std::size_t skip_space(std::string_view t, std::size_t i) {
  while (i < t.size() && std::isspace(static_cast<unsigned char>(t[i])) != 0) ++i;
  return i;
}
// Offsets of `word` in `text` as a whole identifier.
template <class F>
void for_each_word(std::string_view text, std::string_view word, F&& f) {
  if (word.empty()) return;
  for (std::size_t at = text.find(word); at != text.npos; at = text.find(word, at + 1)) {
    const std::size_t end = at + word.size();
    if ((at == 0 || !ident_char(text[at - 1])) && (end == text.size() || !ident_char(text[end]))) {
      if (f(at, end)) return;
    }
  }
}

// A model file that builds the application: `Application{` or `Application(`.
bool looks_like_application(std::string_view text) {
  bool found = false;
  for_each_word(text, "Application", [&](std::size_t, std::size_t end) {
    const std::size_t i = skip_space(text, end);
    found = i < text.size() && (text[i] == '{' || text[i] == '(');
    return found;
  });
  return found;
}

// The identifier starting at `i` (after spaces), or "".
std::string_view ident_at(std::string_view t, std::size_t i, std::size_t* end = nullptr) {
  i = skip_space(t, i);
  std::size_t e = i;
  while (e < t.size() && ident_char(t[e])) ++e;
  if (end != nullptr) *end = e;
  return t.substr(i, e - i);
}

// An rFSM statechart: it calls the rfsm library (`rfsm.state{`, `rfsm.library(...)`, ...).
bool looks_like_statechart(std::string_view text) {
  bool found = false;
  for_each_word(text, "rfsm", [&](std::size_t, std::size_t end) {
    const std::size_t i = skip_space(text, end);
    found = i < text.size() && text[i] == '.' && !ident_at(text, i + 1).empty();
    return found;
  });
  return found;
}

// Where `name = rfsm.` defines the state `name` (after the start, a space, ',' or '{'), or npos.
std::size_t state_definition(std::string_view text, std::string_view name) {
  std::size_t found = text.npos;
  for_each_word(text, name, [&](std::size_t at, std::size_t end) {
    if (at > 0 && std::isspace(static_cast<unsigned char>(text[at - 1])) == 0 &&
        text[at - 1] != ',' && text[at - 1] != '{')
      return false;
    std::size_t i = skip_space(text, end);
    if (i >= text.size() || text[i] != '=' || (i + 1 < text.size() && text[i + 1] == '='))
      return false;
    std::size_t e = 0;
    if (ident_at(text, i + 1, &e) != "rfsm") return false;
    i = skip_space(text, e);
    if (i >= text.size() || text[i] != '.') return false;
    found = at;
    return true;
  });
  return found;
}

// Every file a model names (statecharts, property files, driver files), with the component whose
// config it is (null for the others).
template <class F>
void for_each_file(const model::Model& m, F&& f) {
  auto level = [&](const model::LevelBase& l) {
    if (l.fsm && !l.fsm->file.empty()) f(l.fsm->file, nullptr);
  };
  auto component = [&](const model::Component& c) {
    for (const model::ConfigSource& s : c.config) {
      if (s.kind == model::ConfigSource::Kind::File && !s.file.empty()) f(s.file, &c);
    }
  };
  level(m.application);
  level(m.itasc);
  for (const model::Robot& r : m.robots) component(r);
  for (const model::Object& o : m.objects) component(o);
  component(m.solver);
  for (const model::SetpointGenerator& g : m.setpoint_generators) component(g);
  for (const model::Task& t : m.tasks) {
    level(t);
    if (t.vkc) component(*t.vkc);
    component(t.cc);
  }
  for (const model::Driver& d : m.drivers) {
    if (!d.file.empty()) f(d.file, nullptr);
  }
}

std::string read_disk(const std::string& path) {
  const FileText t = read_text_file(path);
  return t.ok() ? t.text : "";
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  bool initialized = false;
  bool shutdown = false;
  bool exited = false;
  std::map<std::string, std::string> buffers;  // normalised path -> text (open documents)
  std::map<std::string, std::set<std::string>> published;  // root -> files given diagnostics
  std::map<std::string, model::Model> last_good;           // root -> last model that checked clean
  std::map<std::string, std::vector<std::string>> root_files;  // root -> its files (last load)
  std::vector<std::string> out;

  void send(const json& j) {
    out.push_back(j.dump(-1, ' ', false, json::error_handler_t::replace));
  }
  void reply(const json& id, json result) {
    send({{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}});
  }
  void error(const json& id, int code, const std::string& message) {
    send({{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}});
  }
  void notify(const std::string& method, json params) {
    send({{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}});
  }
  void log(const std::string& message, int type = 3) {
    notify("window/logMessage", {{"type", type}, {"message", message}});
  }

  std::string text_of(const std::string& path) {
    if (auto it = buffers.find(path); it != buffers.end()) return it->second;
    return read_disk(path);
  }

  // The application a file belongs to: itself when it returns an Application, else the one of
  // the last check that loaded it, else an application model in its folder (app.lua first).
  std::optional<std::string> root_for(const std::string& path) {
    const std::string text = text_of(path);
    if (path.ends_with(".lua") && looks_like_application(text)) return path;
    for (const auto& [root, files] : root_files) {
      if (std::find(files.begin(), files.end(), path) != files.end()) return root;
    }
    const fs::path dir = fs::path(path).parent_path();
    std::error_code ec;
    std::vector<std::string> candidates;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (!e.is_regular_file(ec) || e.path().extension() != ".lua") continue;
      candidates.push_back(e.path().string());
    }
    std::sort(candidates.begin(), candidates.end(), [](const std::string& a, const std::string& b) {
      const bool aa = fs::path(a).filename() == "app.lua", bb = fs::path(b).filename() == "app.lua";
      return aa != bb ? aa : a < b;
    });
    for (const std::string& c : candidates) {
      if (looks_like_application(text_of(c))) return c;
    }
    return std::nullopt;
  }

  // Publishes `diags` by file: `always` get a (maybe empty) list whatever the check says, so the
  // editor knows they were checked; files `key`'s last check gave diagnostics get an empty list
  // when they have none now, so stale squiggles disappear. `fallback`: the file of a diagnostic
  // that names none. Returns whether `always[0]` got any.
  bool publish(const std::string& key, const Diagnostics& diags,
               const std::vector<std::string>& always, const std::string& fallback) {
    std::map<std::string, json> by_file;
    for (const std::string& f : published[key]) by_file[f] = json::array();
    for (const std::string& f : always) by_file[f] = json::array();
    for (const Diagnostic& d : diags.items()) {
      const std::string file = d.where.known() ? normal(d.where.file) : fallback;
      const std::string text = text_of(file);
      const Range r = d.where.line > 0 ? token_range(text, d.where.line, d.where.column) : Range{};
      std::string message =
          std::string(severity_tag(d.severity)) + "@ " + d.path + ": " + d.message;
      if (!d.help.empty()) message += "\nhelp: " + d.help;
      const int severity = d.severity == Severity::Error     ? 1
                           : d.severity == Severity::Warning ? 2
                                                             : 3;
      by_file[file].push_back({{"range", range_json(r)},
                               {"severity", severity},
                               {"source", "itasc"},
                               {"message", message}});
    }
    std::set<std::string> now;
    for (auto& [file, list] : by_file) {
      if (!list.empty()) now.insert(file);
      notify("textDocument/publishDiagnostics",
             {{"uri", uri_of_path(file)}, {"diagnostics", list}});
    }
    published[key] = now;
    return !always.empty() && now.contains(always.front());
  }

  // Checks the application `root` as `itasc check` does, the open buffers standing in for their
  // files. Returns whether `edited` got diagnostics.
  bool check(const std::string& root, const std::string& edited) {
    Diagnostics diags;
    std::optional<model::Model> m;
    {
      const OpenBuffers stand_in(&buffers);
      m = itasc::load(root, {}, diags);
    }
    std::vector<std::string> files;
    if (m) {
      files = m->source_files;
      for (std::string& f : files) f = normal(f);
      last_good.insert_or_assign(root, std::move(*m));
    } else if (auto it = root_files.find(root); it != root_files.end()) {
      files = it->second;
    }
    if (std::find(files.begin(), files.end(), root) == files.end()) files.push_back(root);
    root_files[root] = files;
    return publish(root, diags, {edited, root}, root);
  }

  // A property or statechart file on its own (no application uses it, or none is there): the
  // checks it allows without one. A .cpf: its XML and values; a statechart: its states,
  // transitions and connectors, loaded in the sandbox as `itasc check` loads it (events raised
  // by other levels are unknown here, so no "never raised" warnings).
  void check_alone(const std::string& path) {
    Diagnostics diags;
    {
      const OpenBuffers stand_in(&buffers);
      const std::string name = fs::path(path).filename().string();
      if (path.ends_with(".cpf")) {
        (void)runtime::read_cpf(path, name, diags);
      } else if (path.ends_with(".lua") && looks_like_statechart(text_of(path))) {
        fsm::ChartLoadOptions o;
        o.warn_unraised_events = false;
        (void)fsm::check_file(path, diags, o);
      }
    }
    publish(path, diags, {path}, path);
  }

  // Whether the last good model of `root` uses `path` (includes, statecharts, property files,
  // driver files).
  bool uses(const std::string& root, const std::string& path) {
    if (auto it = root_files.find(root); it != root_files.end()) {
      if (std::find(it->second.begin(), it->second.end(), path) != it->second.end()) return true;
    }
    auto it = last_good.find(root);
    if (it == last_good.end()) return false;
    bool found = false;
    for_each_file(it->second, [&](const std::string& f, const model::Component*) {
      found = found || normal(f) == path;
    });
    return found;
  }

  void changed(const std::string& path) {
    if (auto root = root_for(path)) {
      // A file the application reports on, or uses, is checked as part of it.
      if (check(*root, path) || *root == path || uses(*root, path)) return;
    }
    check_alone(path);
  }

  // ---- knowledge of the model being edited ----

  const model::Model* model_for(const std::string& path) {
    auto root = root_for(path);
    if (!root) return nullptr;
    auto it = last_good.find(*root);
    return it == last_good.end() ? nullptr : &it->second;
  }

  // The component types whose config names the property file `path` in the last good models:
  // which type a .cpf configures only the model that uses it says.
  std::vector<const runtime::ComponentType*> types_configured_by(const std::string& path) {
    std::vector<const runtime::ComponentType*> out;
    for (const auto& [root, m] : last_good) {
      for_each_file(m, [&](const std::string& f, const model::Component* c) {
        if (c == nullptr || normal(f) != path) return;
        const runtime::ComponentType* t = component_type(c->type);
        if (t != nullptr && std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
      });
    }
    return out;
  }

  // The URDF of a robot or object of the last good model.
  const kinematics::KinematicModel* urdf_of(const model::Model& m, const std::string& entity) {
    const model::Component* c = nullptr;
    for (const model::Robot& r : m.robots) {
      if (r.name == entity) c = &r;
    }
    for (const model::Object& o : m.objects) {
      if (o.name == entity) c = &o;
    }
    if (c == nullptr) return nullptr;
    std::optional<std::string> uri;
    Diagnostics ignore;
    for (const model::ConfigSource& s : c->config) {
      if (s.kind == model::ConfigSource::Kind::Inline) {
        if (const dsl::Field* u = s.properties.field("urdf"); u != nullptr && u->value.is_string())
          uri = u->value.string;
      } else if (auto src = runtime::read_cpf(s.file, "", ignore)) {
        for (const runtime::PropertyNode& p : src->properties) {
          if (p.name == "urdf" && p.kind == runtime::PropertyNode::Kind::Text) uri = p.text;
        }
      }
    }
    const auto urdf = kinematics::urdf_for_entity(c->shipped_urdf, uri, m.base_dir);
    return urdf ? kinematics::cached_model(*urdf, ignore) : nullptr;
  }

  // Names defined in the application's files (works while the model does not load).
  std::vector<std::pair<NamedEntity, std::string>> definitions(const std::string& path) {
    std::vector<std::pair<NamedEntity, std::string>> out;
    std::vector<std::string> files = {path};
    if (auto root = root_for(path)) {
      if (auto it = root_files.find(*root); it != root_files.end()) files = it->second;
      if (std::find(files.begin(), files.end(), path) == files.end()) files.push_back(path);
    }
    for (const std::string& f : files) {
      if (!f.ends_with(".lua")) continue;
      for (NamedEntity& e : named_entities(text_of(f))) out.emplace_back(std::move(e), f);
    }
    return out;
  }

  json completion(const std::string& path, Position pos) {
    const std::string text = text_of(path);
    const std::size_t off = offset_of(text, pos);
    const Context c = context_at(text, off);
    json items = json::array();
    auto item = [&](const std::string& label, int kind, const std::string& detail,
                    const std::string& doc = "") {
      json i = {{"label", label}, {"kind", kind}, {"detail", detail}};
      if (!doc.empty()) i["documentation"] = {{"kind", "markdown"}, {"value", doc}};
      items.push_back(i);
    };
    constexpr int kField = 5, kClass = 7, kValue = 12, kFile = 17, kReference = 18, kEnum = 20;
    if (path.ends_with(".cpf")) {
      // The properties of the type(s) the model configures with this file; of every type while
      // no model that loads uses it. Inside `name="` the name; elsewhere a whole element.
      std::vector<const runtime::ComponentType*> types = types_configured_by(path);
      if (types.empty()) types = component_types_for("");
      std::size_t bol = off;
      while (bol > 0 && text[bol - 1] != '\n') --bol;
      const std::string_view line(text.data() + bol, off - bol);
      const std::size_t q = line.rfind("name=\"");
      const bool in_name = q != std::string_view::npos && line.find('"', q + 6) == line.npos;
      for (const runtime::ComponentType* t : types) {
        for (const runtime::PropertySpec& p : t->properties) {
          item(p.name, kField, t->name + ": " + property_summary(p), p.doc);
          if (!in_name) items.back()["insertText"] = cpf_element(p);
        }
      }
      return items;
    }
    if (c.in_comment) return items;
    const std::string ctor = c.ctor();
    if (c.in_string) {
      const std::string& s = c.string_prefix;
      if (s.rfind("file://", 0) == 0 || c.key == "fsm" || c.key == "file") {
        const fs::path dir = fs::path(path).parent_path();
        std::error_code ec;
        for (auto it = fs::recursive_directory_iterator(dir, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
          if (it.depth() > 2) it.disable_recursion_pending();
          if (!it->is_regular_file(ec)) continue;
          const std::string rel = fs::relative(it->path(), dir, ec).string();
          item("file://" + rel, kFile, "a file of the model's folder");
        }
        return items;
      }
      if (c.key == "type") {
        for (const runtime::ComponentType* t : component_types_for(ctor)) {
          item(t->name, kClass, std::string(model::constructor_of(t->kind)), describe_type(*t));
        }
        return items;
      }
      bool in_chain = false;
      for (const OpenTable& t : c.tables) in_chain = in_chain || t.key == "chain";
      if (in_chain) {
        for (const std::string& p : chain_primitives()) item(p, kEnum, "VKC chain primitive");
        return items;
      }
      // `entity.` in any string (an o1/o2, or a local the model names a frame with, as the drawer
      // example's `local gripper = "pr2.r_gripper_tool_frame"`): the links of its URDF.
      if (const auto dot = s.find('.'); dot != std::string::npos) {
        const model::Model* m = model_for(path);
        const kinematics::KinematicModel* k = m ? urdf_of(*m, s.substr(0, dot)) : nullptr;
        if (k != nullptr) {
          for (const std::string& f : k->frame_names())
            item(s.substr(0, dot + 1) + f, kReference, "frame of " + s.substr(0, dot));
          return items;
        }
      }
      // References by name: the kinds each field may name.
      static const std::map<std::string, std::vector<std::string>> refs = {
          {"task", {"Task"}},
          {"robot", {"Robot"}},
          {"object", {"Object"}},
          {"o1", {"Robot", "Object"}},
          {"o2", {"Robot", "Object"}}};
      if (auto it = refs.find(c.key); it != refs.end()) {
        for (const auto& [e, file] : definitions(path)) {
          if (std::find(it->second.begin(), it->second.end(), e.ctor) == it->second.end()) continue;
          item(c.key == "o1" || c.key == "o2" ? e.name + "." : e.name, kReference, e.ctor);
        }
      }
      return items;
    }
    if (!ctor.empty()) {
      const auto& all = constructors();
      if (auto it = all.find(ctor); it != all.end()) {
        for (const FieldInfo& f : it->second.fields) {
          item(f.name, kField, f.expected + (f.optional ? " (optional)" : " (required)"),
               f.meaning);
        }
      }
      return items;
    }
    for (const auto& [name, info] : constructors())
      item(name, kValue, "constructor " + name + "{...}");
    return items;
  }

  json hover(const std::string& path, Position pos) {
    const std::string text = text_of(path);
    const std::size_t off = offset_of(text, pos);
    const Token tok = token_at(text, off);
    const Context c = context_at(text, tok.begin);
    std::string md;
    if (path.ends_with(".cpf")) {
      // A property's name: what the type(s) this file configures say of it.
      if (tok.quoted) {
        for (const runtime::ComponentType* t : types_configured_by(path)) {
          for (const runtime::PropertySpec& p : t->properties) {
            if (p.name == tok.text) md += (md.empty() ? "" : "\n\n") + describe_property(*t, p);
          }
        }
      }
    } else if (tok.quoted) {
      if (const runtime::ComponentType* t = component_type(tok.text)) {
        md = describe_type(*t);
      } else if (const auto dot = tok.text.find('.'); dot != std::string::npos) {
        const model::Model* m = model_for(path);
        const kinematics::KinematicModel* k = m ? urdf_of(*m, tok.text.substr(0, dot)) : nullptr;
        if (k != nullptr) {
          if (auto fi = k->frame_index(tok.text.substr(dot + 1))) {
            const kinematics::Link& l = k->links()[*fi];
            md = "**" + tok.text + "**: link of " + k->source();
            if (l.parent_joint >= 0) {
              const kinematics::Joint& j = k->joints()[l.parent_joint];
              md += "\n\nparent link `" + k->links()[l.parent_link].name + "`, joint `" + j.name +
                    "` (" + std::string(kinematics::joint_type_name(j.type)) + ")";
            } else {
              md += "\n\nthe root link";
            }
          }
        }
      }
    } else if (!tok.text.empty()) {
      // A field: `priority = ...` inside TaskSetting{.
      std::size_t after = tok.end;
      while (after < text.size() && (text[after] == ' ' || text[after] == '\t')) ++after;
      const std::string ctor = c.ctor();
      if (after < text.size() && text[after] == '=' && !ctor.empty()) {
        const auto& all = constructors();
        if (auto it = all.find(ctor); it != all.end()) {
          for (const FieldInfo& f : it->second.fields) {
            if (f.name != tok.text) continue;
            md = "**" + ctor + "." + f.name + "**: " + f.expected + ", " +
                 (f.optional ? "optional" : "required") + "\n\n" + f.meaning;
          }
        }
      } else if (constructors().contains(tok.text)) {
        const ConstructorInfo& ci = constructors().at(tok.text);
        md = "**" + ci.name + "{...}**\n";
        for (const FieldInfo& f : ci.fields) {
          md += "\n- `" + f.name + "`: " + f.expected + (f.optional ? " (optional)" : "");
        }
      }
    }
    if (md.empty()) return nullptr;
    return {{"contents", {{"kind", "markdown"}, {"value", md}}},
            {"range", range_json({position_of(text, tok.begin), position_of(text, tok.end)})}};
  }

  json definition(const std::string& path, Position pos) {
    const std::string text = text_of(path);
    const Token tok = token_at(text, offset_of(text, pos));
    if (!tok.quoted || tok.text.empty()) return nullptr;
    auto location = [](const std::string& file, Range r) {
      return json{{"uri", uri_of_path(file)}, {"range", range_json(r)}};
    };
    if (tok.text.rfind("file://", 0) == 0) {
      const FileRef ref =
          resolve_model_file(tok.text, fs::path(path).parent_path().string(),
                             FileScope::for_model(fs::path(path).parent_path().string()));
      if (!ref.ok()) return nullptr;
      return location(normal(ref.path), {});
    }
    // A statechart transition's source or target: the state of that name in this file.
    const Context c = context_at(text, tok.begin);
    if (c.key == "tgt" || c.key == "src") {
      std::string state = tok.text;
      if (const auto dot = state.rfind('.'); dot != std::string::npos)
        state = state.substr(dot + 1);
      if (const std::size_t b = state_definition(text, state); b != std::string::npos) {
        return location(path, {position_of(text, b), position_of(text, b + state.size())});
      }
      return nullptr;
    }
    // A name, or a frame `entity.link`: the entity.
    const auto defs = definitions(path);
    for (const std::string& name : {tok.text, tok.text.substr(0, tok.text.find('.'))}) {
      for (const auto& [e, file] : defs) {
        if (e.name != name) continue;
        const std::string t = file == path ? text : text_of(file);
        return location(file, {position_of(t, e.offset), position_of(t, e.offset + e.name.size())});
      }
    }
    return nullptr;
  }

  json symbols(const std::string& path) {
    const std::string text = text_of(path);
    json out = json::array();
    static const std::map<std::string, int> kinds = {{"Application", 2},
                                                     {"iTASC", 2},
                                                     {"iTaSC", 2},
                                                     {"Robot", 5},
                                                     {"Object", 19},
                                                     {"Task", 12},
                                                     {"SetpointGenerator", 12},
                                                     {"Driver", 11},
                                                     {"Solver", 5}};
    // Nest by containment of the entities' tables.
    std::vector<std::pair<NamedEntity, json>> stack;
    auto close_until = [&](std::size_t offset) {
      while (!stack.empty() && stack.back().first.end <= offset) {
        json done = std::move(stack.back().second);
        stack.pop_back();
        (stack.empty() ? out : stack.back().second["children"]).push_back(std::move(done));
      }
    };
    for (const NamedEntity& e : named_entities(text)) {
      auto k = kinds.find(e.ctor);
      if (k == kinds.end()) continue;
      close_until(e.begin);
      const Range full{position_of(text, e.begin), position_of(text, e.end)};
      const Range sel{position_of(text, e.offset), position_of(text, e.offset + e.name.size())};
      stack.emplace_back(e, json{{"name", e.name},
                                 {"detail", e.ctor},
                                 {"kind", k->second},
                                 {"range", range_json(full)},
                                 {"selectionRange", range_json(sel)},
                                 {"children", json::array()}});
    }
    close_until(std::string::npos);
    return out;
  }

  // ---- dispatch ----

  void handle(const json& msg) {
    const bool has_id = msg.contains("id");
    const json id = has_id ? msg["id"] : json(nullptr);
    if (!msg.contains("method") || !msg["method"].is_string()) {
      if (has_id) error(id, kInvalidRequest, "a request needs a method");
      return;
    }
    const std::string method = msg["method"];
    const json params = msg.value("params", json::object());
    if (method == "exit") {
      exited = true;
      return;
    }
    if (method == "initialize") {
      initialized = true;
      reply(id, {{"capabilities",
                  {{"textDocumentSync", {{"openClose", true}, {"change", 1}, {"save", true}}},
                   {"completionProvider", {{"triggerCharacters", {"{", "\"", ".", "/", " "}}}},
                   {"hoverProvider", true},
                   {"definitionProvider", true},
                   {"documentSymbolProvider", true}}},
                 {"serverInfo", {{"name", "itasc"}, {"version", "0.1.0"}}}});
      return;
    }
    if (!initialized) {
      if (has_id) error(id, kServerNotInitialized, "initialize first");
      return;
    }
    if (method == "shutdown") {
      shutdown = true;
      reply(id, nullptr);
      return;
    }
    auto doc_path = [&]() {
      return normal(path_of_uri(params.at("textDocument").at("uri").get<std::string>()));
    };
    auto position = [&]() {
      return Position{params.at("position").at("line").get<int>(),
                      params.at("position").at("character").get<int>()};
    };
    if (method == "textDocument/didOpen") {
      const std::string p = doc_path();
      buffers[p] = params.at("textDocument").at("text").get<std::string>();
      changed(p);
    } else if (method == "textDocument/didChange") {
      const std::string p = doc_path();
      for (const json& ch : params.at("contentChanges")) {
        if (!ch.contains("range")) buffers[p] = ch.at("text").get<std::string>();
      }
      changed(p);
    } else if (method == "textDocument/didSave") {
      changed(doc_path());
    } else if (method == "textDocument/didClose") {
      const std::string p = doc_path();
      buffers.erase(p);
      changed(p);
    } else if (method == "textDocument/completion") {
      reply(id, completion(doc_path(), position()));
    } else if (method == "textDocument/hover") {
      reply(id, hover(doc_path(), position()));
    } else if (method == "textDocument/definition") {
      reply(id, definition(doc_path(), position()));
    } else if (method == "textDocument/documentSymbol") {
      reply(id, symbols(doc_path()));
    } else if (has_id) {
      error(id, kMethodNotFound, "method not supported: " + method);
    }
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}
Server::~Server() = default;
bool Server::exited() const { return impl_->exited; }
int Server::exit_code() const { return impl_->shutdown ? 0 : 1; }

std::vector<std::string> Server::handle(const std::string& message) {
  impl_->out.clear();
  json msg = json::parse(message, nullptr, /*allow_exceptions=*/false);
  if (msg.is_discarded()) {
    impl_->error(nullptr, kParseError, "not JSON: the message is skipped");
  } else if (!msg.is_object()) {
    impl_->error(nullptr, kInvalidRequest, "a message is a JSON object");
  } else {
    try {
      impl_->handle(msg);
    } catch (const std::exception& e) {
      // A request with missing or ill-typed parameters: answered, and the server goes on.
      if (msg.contains("id"))
        impl_->error(msg["id"], kInternalError, std::string("bad request: ") + e.what());
      else
        impl_->log(std::string("ignored a notification: ") + e.what(), 2);
    }
  }
  return std::move(impl_->out);
}

std::string frame(const std::string& body) {
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

int Server::run(std::istream& in, std::ostream& out, std::ostream& log) {
  // A framing problem has no request id to answer: it goes to the log and to the client's.
  auto report = [&](const std::string& what) {
    log << "itasc lsp: " << what << '\n';
    impl_->out.clear();
    impl_->log(what, 2);
    for (const std::string& m : impl_->out) out << frame(m);
    impl_->out.clear();
    out.flush();
  };
  std::string line;
  while (!exited()) {
    std::size_t length = 0;
    bool have_length = false, any_header = false;
    std::string bad_header;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) {
        if (any_header) break;
        continue;
      }
      any_header = true;
      constexpr std::string_view kLength = "Content-Length:";
      if (line.size() > kLength.size() &&
          std::equal(kLength.begin(), kLength.end(), line.begin(),
                     [](char a, char b) { return std::tolower(a) == std::tolower(b); })) {
        try {
          length = std::stoull(line.substr(kLength.size()));
          have_length = true;
        } catch (const std::exception&) {
          bad_header = line.substr(0, 200);
        }
      }
    }
    if (!in) return exit_code();
    if (!have_length) {
      report(bad_header.empty() ? "a message without Content-Length is skipped"
                                : "bad Content-Length header: " + bad_header);
      continue;
    }
    if (length > impl_->options.max_message_bytes) {
      // Read and dropped without being held, so the next message is found again.
      report("a message of " + std::to_string(length) + " bytes is larger than the limit of " +
             std::to_string(impl_->options.max_message_bytes) + " and is skipped");
      in.ignore(static_cast<std::streamsize>(
          std::min<std::size_t>(length, std::numeric_limits<std::streamsize>::max() - 1)));
      if (!in) return exit_code();
      continue;
    }
    std::string body(length, '\0');
    in.read(body.data(), static_cast<std::streamsize>(length));
    if (static_cast<std::size_t>(in.gcount()) != length) return exit_code();
    for (const std::string& reply : handle(body)) out << frame(reply);
    out.flush();
  }
  return exit_code();
}

}  // namespace itasc::lsp
