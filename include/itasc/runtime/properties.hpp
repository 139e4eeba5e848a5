// Component configuration: Orocos `.cpf` property files and the model's inline config tables, read
// into one located form, then checked against the property specs of a component type. Every value
// keeps the file and line it was written at, so a wrong property is reported where the user wrote
// it; a property the user did not write gets its documented default, one the user wrote wrong is
// an error, never silently replaced.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "itasc/core/diagnostic.hpp"

namespace itasc::runtime {

// One property as written: a scalar, an array of scalars, or a struct of named members.
struct PropertyNode {
  enum class Kind : std::uint8_t { Real, Integer, Boolean, Text, Array, Struct };
  std::string name;
  std::string type;  // as declared in the file ("double", "uint", "array", "KDL.Frame", ...)
  Kind kind = Kind::Real;
  double real = 0.0;
  long long integer = 0;
  bool boolean = false;
  std::string text;
  std::vector<PropertyNode> children;  // Array elements or Struct members, in file order
  std::string description;
  SourceRegion where;

  // "a double", "a string", "an array of 3 values", "a struct of type KDL.Frame".
  std::string describe() const;
};

// The properties of one config entry: one `.cpf` file, or one inline table of the model.
struct PropertySource {
  std::string origin;      // the file path, or "inline table"
  std::string model_path;  // e.g. "app.itasc.tasks[1].vkc.config[2]"
  SourceRegion where;      // the file (line 0) or the inline table's location
  std::vector<PropertyNode> properties;
};

// Reads an Orocos XML property file: <properties> holding <simple name type> (with <description>
// and <value>) and <struct name type> of nested simple/struct elements. Types: double, float,
// int, uint, long, ulong, short, ushort, bool, string, char; `struct type="array"` (and the
// RTT sequence types ints, doubles, strings, bools) is an array. Returns nullopt after adding a
// diagnostic (with file and line) when the file is unreadable or malformed; a file that parses
// but has a bad value gets one diagnostic per bad value and still returns what was readable.
std::optional<PropertySource> read_cpf(const std::string& path, const std::string& model_path,
                                       Diagnostics& diags);
// Same, from text (tests, generated files); `path` is only used for messages.
std::optional<PropertySource> parse_cpf(std::string_view text, const std::string& path,
                                        const std::string& model_path, Diagnostics& diags);

// What a component type accepts.
enum class ValueType : std::uint8_t {
  Real,
  Integer,
  Count,  // a non-negative integer
  Boolean,
  Text,
  RealArray,
  IntegerArray,
  TextArray,
  RealMap,  // named numbers: a struct of doubles in a file, a {name = value} table inline
  // Named structs (a struct of structs in a file, {name = {...}} inline), kept as written in
  // ConfigValue::nodes for the component to check member by member (model-defined frames).
  Table,
};
std::string_view value_type_name(ValueType t);  // "double", "int", "uint", "bool", "string", ...
bool is_array(ValueType t);

// The length an array must have: any, a fixed number, or a size known only at deployment (the
// number of outputs of a task, of joints of a robot, or the value of another property).
struct ArraySize {
  int fixed = -1;    // -1: not fixed
  std::string ref;   // e.g. "n_outputs", "n_joints", or the name of a Count property
  static ArraySize any() { return {}; }
  static ArraySize of(int n) { return {n, {}}; }
  static ArraySize by(std::string name) { return {-1, std::move(name)}; }
};

struct PropertySpec {
  PropertySpec() = default;
  PropertySpec(std::string n, ValueType t) : name(std::move(n)), type(t) {}
  // Chainable setup: PropertySpec("max_vel", ValueType::RealArray).needed().at_least(0)...
  PropertySpec& needed() { required = true; return *this; }
  PropertySpec& default_to(double v) { default_real = v; default_bool = v != 0.0; return *this; }
  PropertySpec& default_to(std::string v) { default_text = std::move(v); return *this; }
  PropertySpec& no_default() { has_default = false; return *this; }
  PropertySpec& at_least(double v) { min = v; return *this; }
  PropertySpec& at_most(double v) { max = v; return *this; }
  PropertySpec& sized(ArraySize s) { size = std::move(s); return *this; }
  PropertySpec& broadcasts() { scalar_broadcasts = true; return *this; }
  PropertySpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  PropertySpec& described(std::string d) { doc = std::move(d); return *this; }

  std::string name;
  ValueType type = ValueType::Real;
  bool required = false;
  // Default for optional properties: scalars take `default_real` / `default_text` /
  // `default_bool`; arrays are filled with `default_real` (or `default_text`) to their size.
  // `has_default == false` for an optional property means "absent unless written".
  bool has_default = true;
  double default_real = 0.0;
  bool default_bool = false;
  std::string default_text;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  ArraySize size;
  bool scalar_broadcasts = false;  // an array property may be written as one scalar for all
  std::vector<std::string> choices;  // allowed texts (for Text and TextArray), empty: any
  std::string doc;                   // one line for `itasc components` and the README
};

// A checked value.
struct ConfigValue {
  std::string name;
  ValueType type = ValueType::Real;
  bool given = false;  // written by the user (else the default)
  double real = 0.0;
  long long integer = 0;
  bool boolean = false;
  std::string text;
  std::vector<double> reals;  // RealArray and IntegerArray (as doubles); RealMap values
  std::vector<std::string> texts;  // TextArray; RealMap names
  std::vector<PropertyNode> nodes;  // Table: its members as written
  SourceRegion where;
  std::string model_path;
};

// Sizes known at deployment, for ArraySize::by("n_outputs") and friends.
struct SizeContext {
  std::vector<std::pair<std::string, int>> sizes;
  void set(std::string name, int n);
  std::optional<int> get(std::string_view name) const;
};

// The checked configuration of one component: a value for every spec'd property that is given
// or has a default. Lookup by name for deployment code; never used on the cycle path.
class Config {
 public:
  const ConfigValue* find(std::string_view name) const;
  double real(std::string_view name) const;       // 0 when absent
  long long integer(std::string_view name) const;  // 0 when absent
  bool boolean(std::string_view name) const;
  const std::string& text(std::string_view name) const;
  std::span<const double> reals(std::string_view name) const;
  std::span<const std::string> texts(std::string_view name) const;
  bool given(std::string_view name) const;

  std::vector<ConfigValue> values;
};

// Checks the sources (applied in order; a later source overrides a property an earlier one set)
// against `specs`: unknown property (with did-you-mean), ill-typed value, value out of range,
// text not among the choices, wrong array size, missing required property, and a property set
// twice in one source are errors located at the property, with `<component_path>` and the
// property name as model path. `type_name` names the component type in messages; a missing
// property is located at the last source, else at `component_where` (the entity in the model).
Config check_config(std::span<const PropertySpec> specs, std::span<const PropertySource> sources,
                    const SizeContext& sizes, std::string_view type_name,
                    std::string_view component_path, Diagnostics& diags,
                    const SourceRegion& component_where = {});

}  // namespace itasc::runtime
