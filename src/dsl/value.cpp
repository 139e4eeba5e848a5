#include "itasc/dsl/value.hpp"

#include <cmath>
#include <cstdio>

namespace itasc::dsl {

const Field* Value::field(std::string_view key) const {
  for (const Field& f : fields) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

const Value* Value::get(std::string_view key) const {
  const Field* f = field(key);
  return f ? &f->value : nullptr;
}

std::string_view Value::get_string(std::string_view key) const {
  const Value* v = get(key);
  return v && v->is_string() ? std::string_view(v->string) : std::string_view();
}

std::string_view Value::type_name() const {
  switch (kind) {
    case ValueKind::Nil: return "nil";
    case ValueKind::Boolean: return "boolean";
    case ValueKind::Number: return "number";
    case ValueKind::String: return "string";
    case ValueKind::Table: return "table";
    case ValueKind::Function: return "function";
    case ValueKind::Other: return "userdata";
  }
  return "nil";
}

std::string Value::describe() const {
  switch (kind) {
    case ValueKind::Nil: return "nil";
    case ValueKind::Boolean: return boolean ? "true" : "false";
    case ValueKind::Number: return format_number(number, integer);
    case ValueKind::String: return string;
    case ValueKind::Table: return cls + "{...}";
    case ValueKind::Function: return "function";
    case ValueKind::Other: return "userdata";
  }
  return "nil";
}

std::string format_number(double v, bool integer) {
  char buf[64];
  if (integer) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    return buf;
  }
  if (std::isnan(v)) return v > 0 ? "nan" : "-nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::snprintf(buf, sizeof buf, "%.14g", v);
  std::string s = buf;
  // Lua 5.4 marks a float that looks like an integer with ".0".
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace itasc::dsl
