// The value tree a model file evaluates to: what the Lua chunk built, copied out of the Lua state
// into plain C++ data, each node knowing where it was written. The verifier (meta, model) and the
// compile step only ever see this tree, never Lua.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"

namespace itasc::dsl {

enum class ValueKind : std::uint8_t { Nil, Boolean, Number, String, Table, Function, Other };

struct Field;

struct Value {
  ValueKind kind = ValueKind::Nil;
  // The constructor that built this table ("Task", "iTASC", "Frame"); empty for a plain table
  // `{...}` and for scalars. The alias iTaSC is recorded as iTASC.
  std::string cls;
  bool boolean = false;
  double number = 0.0;
  bool integer = false;  // a Lua integer (1) rather than a float (1.0)
  std::string string;
  std::vector<Field> fields;  // string keys, in source order (unlocated ones last, by name)
  std::vector<Value> array;   // entries [1..n]
  // A constructed table: where its constructor was called. Any other node: where it is written
  // (for a field, the line of its key), else the nearest enclosing known location.
  SourceRegion where;

  bool is_nil() const { return kind == ValueKind::Nil; }
  bool is_string() const { return kind == ValueKind::String; }
  bool is_number() const { return kind == ValueKind::Number; }
  bool is_table() const { return kind == ValueKind::Table; }
  bool is_object(std::string_view c) const { return is_table() && cls == c; }

  const Field* field(std::string_view key) const;  // nullptr when absent
  const Value* get(std::string_view key) const;    // the field's value, nullptr when absent
  // The string value of field `key`, or "" when absent or not a string.
  std::string_view get_string(std::string_view key) const;

  // Lua's type name: nil, boolean, number, string, table, function, userdata.
  std::string_view type_name() const;
  // A short rendering for messages: strings as they are, numbers as Lua prints them,
  // tables as `Task{...}` / `{...}`.
  std::string describe() const;
};

struct Field {
  std::string key;
  SourceRegion where;  // the key itself where it could be located, else the table's location
  Value value;
};

// A number as Lua 5.4's tostring prints it: 3, 2.5, 1.0, 1e+20.
std::string format_number(double v, bool integer);

}  // namespace itasc::dsl
