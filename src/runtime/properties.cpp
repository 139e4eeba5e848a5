#include "itasc/runtime/properties.hpp"

#include <tinyxml2.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "itasc/core/files.hpp"
#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"

namespace itasc::runtime {

namespace {

using Kind = PropertyNode::Kind;

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

std::string format_real(double v) {
  std::ostringstream ss;
  ss.precision(15);
  ss << v;
  return ss.str();
}

bool parse_real(const std::string& s, double& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

bool parse_integer(const std::string& s, long long& out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoll(s.c_str(), &end, 10);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

enum class Declared { Real, Integer, Unsigned, Boolean, Text, Char, Unknown };

Declared declared_scalar(std::string_view t) {
  if (t == "double" || t == "float") return Declared::Real;
  if (t == "int" || t == "long" || t == "short" || t == "llong") return Declared::Integer;
  if (t == "uint" || t == "ulong" || t == "ushort" || t == "ullong") return Declared::Unsigned;
  if (t == "bool") return Declared::Boolean;
  if (t == "string") return Declared::Text;
  if (t == "char") return Declared::Char;
  return Declared::Unknown;
}

bool is_sequence_type(std::string_view t) {
  return t == "array" || t == "ints" || t == "doubles" || t == "strings" || t == "bools" ||
         t == "floats" || t == "uints";
}

struct CpfReader {
  const std::string& path;
  Diagnostics& diags;
  std::string model_path;

  SourceRegion at(const tinyxml2::XMLElement* e) const { return {path, e->GetLineNum(), 0}; }

  std::optional<PropertyNode> simple(const tinyxml2::XMLElement* e, const std::string& where) {
    PropertyNode n;
    n.where = at(e);
    const char* name = e->Attribute("name");
    const char* type = e->Attribute("type");
    n.name = name ? name : "";
    const std::string p = where + (n.name.empty() ? "" : "." + n.name);
    if (!type) {
      diags.error(p, "<simple> property '" + n.name + "' has no type attribute", n.where,
                  "write type=\"double\" (or float, int, uint, long, bool, string, char)");
      return std::nullopt;
    }
    n.type = type;
    std::string value;
    bool has_value = false;
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      if (tag == "value") {
        value = c->GetText() ? c->GetText() : "";
        has_value = true;
      } else if (tag == "description") {
        n.description = c->GetText() ? trim(c->GetText()) : "";
      } else {
        diags.error(p, "unexpected element <" + tag + "> in <simple> property '" + n.name + "'",
                    at(c), "a <simple> holds <description> and <value>");
      }
    }
    if (!has_value) {
      diags.error(p, "property '" + n.name + "' has no <value>", n.where);
      return std::nullopt;
    }
    const std::string v = trim(value);
    switch (declared_scalar(n.type)) {
      case Declared::Real:
        n.kind = Kind::Real;
        if (!parse_real(v, n.real) || !std::isfinite(n.real)) {
          diags.error(p, "value '" + v + "' of property '" + n.name + "' is not a " + n.type,
                      n.where);
          return std::nullopt;
        }
        return n;
      case Declared::Integer:
      case Declared::Unsigned:
        n.kind = Kind::Integer;
        if (!parse_integer(v, n.integer)) {
          diags.error(p, "value '" + v + "' of property '" + n.name + "' is not an integer (" +
                             n.type + ")",
                      n.where);
          return std::nullopt;
        }
        if (declared_scalar(n.type) == Declared::Unsigned && n.integer < 0) {
          diags.error(p, "value " + v + " of property '" + n.name + "' is negative but its type is " +
                             n.type,
                      n.where);
          return std::nullopt;
        }
        return n;
      case Declared::Boolean:
        n.kind = Kind::Boolean;
        if (v == "1" || v == "true") {
          n.boolean = true;
        } else if (v == "0" || v == "false") {
          n.boolean = false;
        } else {
          diags.error(p, "value '" + v + "' of property '" + n.name + "' is not a bool", n.where,
                      "write 1, 0, true or false");
          return std::nullopt;
        }
        return n;
      case Declared::Text:
        n.kind = Kind::Text;
        n.text = value;  // strings keep their spaces
        return n;
      case Declared::Char:
        n.kind = Kind::Text;
        n.text = value;
        if (n.text.size() != 1) {
          diags.error(p, "value '" + value + "' of property '" + n.name + "' is not one char",
                      n.where);
          return std::nullopt;
        }
        return n;
      case Declared::Unknown:
        break;
    }
    diags.error(p, "unknown property type '" + n.type + "' of property '" + n.name + "'", n.where,
                "known types: double, float, int, uint, long, bool, string, char");
    return std::nullopt;
  }

  std::optional<PropertyNode> structure(const tinyxml2::XMLElement* e, const std::string& where) {
    PropertyNode n;
    n.where = at(e);
    const char* name = e->Attribute("name");
    const char* type = e->Attribute("type");
    n.name = name ? name : "";
    n.type = type ? type : "";
    const std::string p = where + (n.name.empty() ? "" : "." + n.name);
    n.kind = is_sequence_type(n.type) ? Kind::Array : Kind::Struct;
    bool ok = true;
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      if (tag == "description") {
        n.description = c->GetText() ? trim(c->GetText()) : "";
        continue;
      }
      std::optional<PropertyNode> child;
      if (tag == "simple") {
        child = simple(c, p);
      } else if (tag == "struct") {
        child = structure(c, p);
      } else {
        diags.error(p, "unexpected element <" + tag + "> in <struct> '" + n.name + "'", at(c),
                    "a <struct> holds <description>, <simple> and <struct> elements");
        ok = false;
        continue;
      }
      if (!child) {
        ok = false;
        continue;
      }
      n.children.push_back(std::move(*child));
    }
    if (!ok) return std::nullopt;
    return n;
  }
};

const char* article(std::string_view word) {
  return (!word.empty() && std::string_view("aeiou").find(word[0]) != std::string_view::npos)
             ? "an"
             : "a";
}

}  // namespace

std::string PropertyNode::describe() const {
  switch (kind) {
    case Kind::Real:
    case Kind::Integer:
    case Kind::Boolean:
    case Kind::Text:
      return std::string(article(type)) + " " + type;
    case Kind::Array:
      return "an array of " + std::to_string(children.size()) +
             (children.size() == 1 ? " value" : " values");
    case Kind::Struct:
      return type.empty() ? "a struct" : "a struct of type " + type;
  }
  return "a value";
}

std::optional<PropertySource> parse_cpf(std::string_view text, const std::string& path,
                                        const std::string& model_path, Diagnostics& diags) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    const char* msg = doc.ErrorStr();
    diags.error(model_path, std::string("malformed property file: ") + (msg ? msg : "XML error"),
                {path, doc.ErrorLineNum(), 0});
    return std::nullopt;
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "properties") {
    diags.error(model_path,
                std::string("not an Orocos property file: root element is <") +
                    (root ? root->Name() : "") + ">, expected <properties>",
                {path, root ? root->GetLineNum() : 1, 0});
    return std::nullopt;
  }
  PropertySource src;
  src.origin = path;
  src.model_path = model_path;
  src.where = {path, root->GetLineNum(), 0};
  CpfReader reader{path, diags, model_path};
  for (auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    std::optional<PropertyNode> n;
    if (tag == "simple") {
      n = reader.simple(e, model_path);
    } else if (tag == "struct") {
      n = reader.structure(e, model_path);
    } else {
      diags.error(model_path, "unexpected element <" + tag + "> in <properties>",
                  {path, e->GetLineNum(), 0}, "a property file holds <simple> and <struct> elements");
      continue;
    }
    if (n) src.properties.push_back(std::move(*n));
  }
  return src;
}

std::optional<PropertySource> read_cpf(const std::string& path, const std::string& model_path,
                                       Diagnostics& diags) {
  // A regular file of bounded size only: a FIFO or /dev/zero would block or never end.
  const FileText file = read_text_file(path);
  if (!file.ok()) {
    diags.error(model_path,
                file.status == FileStatus::NotFound
                    ? "non-existing configuration file " + path
                    : "cannot read configuration file: " + file.message,
                {path, 0, 0});
    return std::nullopt;
  }
  return parse_cpf(file.text, path, model_path, diags);
}

// ---------------------------------------------------------------------------------------------

std::string_view value_type_name(ValueType t) {
  switch (t) {
    case ValueType::Real: return "double";
    case ValueType::Integer: return "int";
    case ValueType::Count: return "uint";
    case ValueType::Boolean: return "bool";
    case ValueType::Text: return "string";
    case ValueType::RealArray: return "array of double";
    case ValueType::IntegerArray: return "array of int";
    case ValueType::TextArray: return "array of string";
    case ValueType::RealMap: return "struct of named doubles";
    case ValueType::Table: return "struct of named structs";
  }
  return "?";
}

bool is_array(ValueType t) {
  return t == ValueType::RealArray || t == ValueType::IntegerArray || t == ValueType::TextArray;
}

void SizeContext::set(std::string name, int n) {
  for (auto& [k, v] : sizes) {
    if (k == name) {
      v = n;
      return;
    }
  }
  sizes.emplace_back(std::move(name), n);
}

std::optional<int> SizeContext::get(std::string_view name) const {
  for (const auto& [k, v] : sizes) {
    if (k == name) return v;
  }
  return std::nullopt;
}

const ConfigValue* Config::find(std::string_view name) const {
  for (const ConfigValue& v : values) {
    if (v.name == name) return &v;
  }
  return nullptr;
}
double Config::real(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v ? v->real : 0.0;
}
long long Config::integer(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v ? v->integer : 0;
}
bool Config::boolean(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v && v->boolean;
}
const std::string& Config::text(std::string_view name) const {
  static const std::string empty;
  const ConfigValue* v = find(name);
  return v ? v->text : empty;
}
std::span<const double> Config::reals(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v ? std::span<const double>(v->reals) : std::span<const double>();
}
std::span<const std::string> Config::texts(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v ? std::span<const std::string>(v->texts) : std::span<const std::string>();
}
bool Config::given(std::string_view name) const {
  const ConfigValue* v = find(name);
  return v && v->given;
}

namespace {

struct Checker {
  std::string_view type_name;
  std::string_view component_path;
  Diagnostics& diags;

  std::string path_of(const PropertySource& src, const std::string& prop) const {
    std::string p = src.model_path.empty() ? std::string(component_path) : src.model_path;
    return p + "." + prop;
  }

  bool range_ok(const PropertySpec& s, double v, const std::string& label, const SourceRegion& w,
                const std::string& path) const {
    // An inline Lua value can be nan or inf (0/0, math.huge); both pass the comparisons below
    // and would only fail when the component runs.
    if (std::isnan(v)) {
      diags.error(path, label + ": number value=nan is not a number", w);
      return false;
    }
    if (std::isinf(v)) {
      diags.error(path, label + ": number value=" + format_real(v) + " is not finite", w);
      return false;
    }
    if (v < s.min) {
      diags.error(path, label + ": number value=" + format_real(v) + " beneath min=" +
                            format_real(s.min), w);
      return false;
    }
    if (v > s.max) {
      diags.error(path, label + ": number value=" + format_real(v) + " above max=" +
                            format_real(s.max), w);
      return false;
    }
    return true;
  }

  bool choice_ok(const PropertySpec& s, const std::string& v, const std::string& label,
                 const SourceRegion& w, const std::string& path) const {
    if (s.choices.empty()) return true;
    for (const std::string& c : s.choices) {
      if (c == v) return true;
    }
    std::string valid;
    for (const std::string& c : s.choices) valid += (valid.empty() ? "" : ", ") + c;
    diags.error(path, label + ": invalid enum value: " + v + " (valid: " + valid + ")", w,
                did_you_mean(v, s.choices));
    return false;
  }

  // One scalar of the expected element type; `label` names it in messages.
  bool scalar(const PropertySpec& s, ValueType elem, const PropertyNode& n, ConfigValue& out,
              const std::string& label, const std::string& path) const {
    const auto wrong = [&](std::string_view expected) {
      diags.error(path, label + ": expected " + std::string(article(expected)) + " " +
                            std::string(expected) + " but got " + n.describe(),
                  n.where);
      return false;
    };
    switch (elem) {
      case ValueType::Real:
        if (n.kind == Kind::Real) {
          out.real = n.real;
        } else if (n.kind == Kind::Integer) {
          out.real = static_cast<double>(n.integer);
        } else {
          return wrong("double");
        }
        return range_ok(s, out.real, label, n.where, path);
      case ValueType::Integer:
      case ValueType::Count: {
        if (n.kind == Kind::Integer) {
          out.integer = n.integer;
        } else if (n.kind == Kind::Real && n.type == "number" && std::floor(n.real) == n.real &&
                   std::abs(n.real) < 9e15) {
          out.integer = static_cast<long long>(n.real);  // an inline Lua float like 3.0
        } else {
          return wrong(elem == ValueType::Count ? "uint" : "int");
        }
        if (elem == ValueType::Count && out.integer < 0) {
          diags.error(path, label + ": number value=" + std::to_string(out.integer) +
                                " beneath min=0",
                      n.where);
          return false;
        }
        out.real = static_cast<double>(out.integer);
        return range_ok(s, out.real, label, n.where, path);
      }
      case ValueType::Boolean:
        if (n.kind != Kind::Boolean) return wrong("bool");
        out.boolean = n.boolean;
        return true;
      case ValueType::Text:
        if (n.kind != Kind::Text) return wrong("string");
        out.text = n.text;
        return choice_ok(s, n.text, label, n.where, path);
      default:
        return false;
    }
  }

  std::optional<int> expected_size(const PropertySpec& s, const SizeContext& sizes,
                                   const Config& cfg, std::string& why) const {
    if (s.size.fixed >= 0) return s.size.fixed;
    if (s.size.ref.empty()) return std::nullopt;
    if (auto n = sizes.get(s.size.ref)) {
      why = s.size.ref;
      return *n;
    }
    if (const ConfigValue* v = cfg.find(s.size.ref); v && (v->given || s.required)) {
      why = "property " + s.size.ref;
      return static_cast<int>(v->integer);
    }
    if (const ConfigValue* v = cfg.find(s.size.ref)) {
      why = "property " + s.size.ref;
      return static_cast<int>(v->integer);
    }
    return std::nullopt;
  }

  bool value(const PropertySpec& s, const PropertyNode& n, ConfigValue& out,
             const std::string& path, std::optional<int> size, const std::string& why) const {
    const std::string label = "property '" + s.name + "'";
    if (s.type == ValueType::Table) {
      if (n.kind != Kind::Struct && !(n.kind == Kind::Array && n.children.empty())) {
        diags.error(path, label + ": expected a struct of named structs but got " + n.describe(),
                    n.where);
        return false;
      }
      out.nodes = n.children;  // checked by the component type that declared it
      return true;
    }
    if (s.type == ValueType::RealMap) {
      if (n.kind != Kind::Struct && !(n.kind == Kind::Array && n.children.empty())) {
        diags.error(path, label + ": expected a struct of named doubles but got " + n.describe(),
                    n.where);
        return false;
      }
      bool ok = true;
      for (const PropertyNode& c : n.children) {
        ConfigValue one;
        if (!scalar(s, ValueType::Real, c, one, label + " member '" + c.name + "'", path)) {
          ok = false;
          continue;
        }
        out.texts.push_back(c.name);
        out.reals.push_back(one.real);
      }
      return ok;
    }
    if (!is_array(s.type)) {
      if (n.kind == Kind::Array || n.kind == Kind::Struct) {
        diags.error(path, label + ": expected " + std::string(article(value_type_name(s.type))) +
                              " " + std::string(value_type_name(s.type)) + " but got " +
                              n.describe(),
                    n.where);
        return false;
      }
      return scalar(s, s.type, n, out, label, path);
    }
    const ValueType elem = s.type == ValueType::RealArray      ? ValueType::Real
                           : s.type == ValueType::IntegerArray ? ValueType::Integer
                                                               : ValueType::Text;
    if (n.kind != Kind::Array) {
      if (s.scalar_broadcasts && n.kind != Kind::Struct) {
        ConfigValue one;
        if (!scalar(s, elem, n, one, label, path)) return false;
        const int count = size.value_or(1);
        out.reals.assign(count, one.real);
        out.texts.assign(elem == ValueType::Text ? count : 0, one.text);
        return true;
      }
      diags.error(path, label + ": expected an " + std::string(value_type_name(s.type)) +
                            (size ? " of size " + std::to_string(*size) : std::string()) +
                            " but got " + n.describe(),
                  n.where,
                  n.kind == Kind::Struct ? "" : "write <struct name=\"" + s.name +
                                                    "\" type=\"array\"> with one <simple> per element");
      return false;
    }
    if (size && static_cast<int>(n.children.size()) != *size) {
      diags.error(path, label + ": array of " + std::to_string(n.children.size()) +
                            " values, expected " + std::to_string(*size) +
                            (why.empty() ? "" : " (" + why + ")"),
                  n.where);
      return false;
    }
    bool ok = true;
    for (std::size_t i = 0; i < n.children.size(); ++i) {
      ConfigValue one;
      const PropertyNode& c = n.children[i];
      if (c.kind == Kind::Array || c.kind == Kind::Struct) {
        diags.error(path, label + " element [" + std::to_string(i + 1) + "]: expected " +
                              std::string(article(value_type_name(elem))) + " " +
                              std::string(value_type_name(elem)) + " but got " + c.describe(),
                    c.where);
        ok = false;
        continue;
      }
      if (!scalar(s, elem, c, one, label + " element [" + std::to_string(i + 1) + "]", path)) {
        ok = false;
        continue;
      }
      if (elem == ValueType::Text) {
        out.texts.push_back(one.text);
      } else {
        out.reals.push_back(elem == ValueType::Real ? one.real : static_cast<double>(one.integer));
      }
    }
    return ok;
  }
};

}  // namespace

Config check_config(std::span<const PropertySpec> specs, std::span<const PropertySource> sources,
                    const SizeContext& sizes, std::string_view type_name,
                    std::string_view component_path, Diagnostics& diags,
                    const SourceRegion& component_where) {
  Checker ck{type_name, component_path, diags};
  Config cfg;
  std::vector<std::string> names;
  names.reserve(specs.size());
  for (const PropertySpec& s : specs) names.push_back(s.name);

  // Scalars first, so array sizes can refer to a Count property written in the same config.
  std::vector<const PropertySpec*> order;
  for (const PropertySpec& s : specs) {
    if (!is_array(s.type)) order.push_back(&s);
  }
  for (const PropertySpec& s : specs) {
    if (is_array(s.type)) order.push_back(&s);
  }

  // Unknown and duplicated properties.
  for (const PropertySource& src : sources) {
    for (std::size_t i = 0; i < src.properties.size(); ++i) {
      const PropertyNode& n = src.properties[i];
      bool known = false;
      for (const PropertySpec& s : specs) known = known || s.name == n.name;
      if (!known) {
        std::string help = did_you_mean(n.name, names);
        if (help.empty()) {
          std::string all;
          for (const std::string& s : names) all += (all.empty() ? "" : ", ") + s;
          help = all.empty() ? std::string(type_name) + " takes no properties"
                             : "properties of " + std::string(type_name) + ": " + all;
        }
        diags.error(ck.path_of(src, n.name),
                    "unknown property '" + n.name + "' for " + std::string(type_name), n.where,
                    help);
        continue;
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (src.properties[j].name == n.name) {
          diags.error(ck.path_of(src, n.name),
                      "property '" + n.name + "' set twice (first at line " +
                          std::to_string(src.properties[j].where.line) + ")",
                      n.where);
          break;
        }
      }
    }
  }

  for (const PropertySpec* sp : order) {
    const PropertySpec& s = *sp;
    // The last source that writes it wins.
    const PropertyNode* node = nullptr;
    const PropertySource* from = nullptr;
    for (const PropertySource& src : sources) {
      for (const PropertyNode& n : src.properties) {
        if (n.name == s.name) {
          node = &n;
          from = &src;
        }
      }
    }
    std::string why;
    const std::optional<int> size = ck.expected_size(s, sizes, cfg, why);
    ConfigValue v;
    v.name = s.name;
    v.type = s.type;
    if (node) {
      v.given = true;
      v.where = node->where;
      v.model_path = ck.path_of(*from, s.name);
      if (!ck.value(s, *node, v, v.model_path, size, why)) continue;
      cfg.values.push_back(std::move(v));
      continue;
    }
    if (s.required) {
      const PropertySource* last = sources.empty() ? nullptr : &sources.back();
      std::string where_written;
      for (const PropertySource& src : sources) {
        where_written += (where_written.empty() ? "" : ", ") + src.origin;
      }
      diags.error(std::string(component_path),
                  "missing required property '" + s.name + "' (" +
                      std::string(value_type_name(s.type)) + ") of " + std::string(type_name),
                  last ? last->where : component_where,
                  where_written.empty() ? "add a config entry with '" + s.name + "'"
                                        : "add '" + s.name + "' to " + where_written);
      continue;
    }
    if (!s.has_default) continue;
    v.model_path = std::string(component_path) + "." + s.name;
    v.real = s.default_real;
    v.integer = static_cast<long long>(s.default_real);
    v.boolean = s.default_bool;
    v.text = s.default_text;
    if (is_array(s.type)) {
      if (!size) continue;  // size unknown: no default can be made
      if (s.type == ValueType::TextArray) {
        v.texts.assign(*size, s.default_text);
      } else {
        v.reals.assign(*size, s.default_real);
      }
    }
    cfg.values.push_back(std::move(v));
  }
  return cfg;
}

}  // namespace itasc::runtime
