// Inline config tables of a model (config = {{Kp = 2}}) as property sources, next to the .cpf
// reader (properties.cpp): both feed check_config.
#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/value.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::runtime {

// ---------------------------------------------------------------------------------------------
// Inline config tables.

namespace {

PropertyNode node_of(const dsl::Value& v, const std::string& name, const std::string& path,
                     Diagnostics& diags, bool& ok) {
  PropertyNode n;
  n.name = name;
  n.where = v.where;
  switch (v.kind) {
    case dsl::ValueKind::Number:
      n.type = "number";
      if (v.integer) {
        n.kind = PropertyNode::Kind::Integer;
        n.integer = static_cast<long long>(v.number);
      } else {
        n.kind = PropertyNode::Kind::Real;
        n.real = v.number;
      }
      break;
    case dsl::ValueKind::Boolean:
      n.type = "bool";
      n.kind = PropertyNode::Kind::Boolean;
      n.boolean = v.boolean;
      break;
    case dsl::ValueKind::String:
      n.type = "string";
      n.kind = PropertyNode::Kind::Text;
      n.text = v.string;
      break;
    case dsl::ValueKind::Table:
      n.type = "table";
      if (!v.fields.empty()) {
        n.kind = PropertyNode::Kind::Struct;
        for (const dsl::Field& f : v.fields) {
          n.children.push_back(node_of(f.value, f.key, path + "." + f.key, diags, ok));
          n.children.back().where = f.where.known() ? f.where : f.value.where;
        }
      } else {
        n.kind = PropertyNode::Kind::Array;
        for (std::size_t i = 0; i < v.array.size(); ++i) {
          n.children.push_back(node_of(v.array[i], "[" + std::to_string(i + 1) + "]",
                                       path + "[" + std::to_string(i + 1) + "]", diags, ok));
        }
      }
      break;
    default:
      diags.error(path, "a property value must be a number, a string, a boolean or a table, not a " +
                            std::string(v.type_name()),
                  v.where);
      ok = false;
      n.kind = PropertyNode::Kind::Struct;
      n.type = std::string(v.type_name());
      break;
  }
  return n;
}

}  // namespace

PropertySource inline_properties(const dsl::Value& table, std::string model_path,
                                 Diagnostics& diags) {
  PropertySource src;
  src.origin = "inline table";
  src.model_path = std::move(model_path);
  src.where = table.where;
  bool ok = true;
  for (const dsl::Field& f : table.fields) {
    PropertyNode n = node_of(f.value, f.key, src.model_path + "." + f.key, diags, ok);
    if (f.where.known()) n.where = f.where;
    src.properties.push_back(std::move(n));
  }
  for (std::size_t i = 0; i < table.array.size(); ++i) {
    diags.error(src.model_path + "[" + std::to_string(i + 1) + "]",
                "an inline config table holds named properties (name = value), not a list entry",
                table.array[i].where);
  }
  return src;
}


}  // namespace itasc::runtime
