// The metamodelling engine (M3), after uMF: specs that check a value tree and report every
// violation with uMF's messages. A metamodel is plain data built from these functions:
//
//   auto task = meta::Object("Task", {.dict = {{"name", meta::String()}, {"uri", meta::String()}},
//                                     .sealed = meta::Sealed::Both, .optional = {"uri"}});
//   meta::check(*task, value, "app.itasc.tasks[1]", diags);
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/value.hpp"

namespace itasc::meta {

class Spec;
using SpecPtr = std::shared_ptr<const Spec>;
struct TableOptions;
struct NumberOptions;

// What a spec is, for tools that explain a model as it is written (an editor's completion and
// hover): its kind and, where it has them, its fields, bounds or values.
struct SpecInfo {
  enum class Kind : std::uint8_t { String, Number, Bool, Enum, Any, Table, Object };
  Kind kind = Kind::Any;
  std::string cls;                                 // Object: the constructor's name
  const TableOptions* table = nullptr;             // Table and Object
  const NumberOptions* number = nullptr;           // Number
  const std::vector<std::string>* values = nullptr;  // Enum
};

class Spec {
 public:
  virtual ~Spec() = default;
  // Checks `v` found at model path `path`; adds a diagnostic per violation and returns true when
  // there was none.
  virtual bool check(const dsl::Value& v, const std::string& path, Diagnostics& diags) const = 0;
  // Whether `v` has the shape of this spec (right Lua type, right class); picks the spec of an
  // array entry among several, as uMF does.
  virtual bool accepts(const dsl::Value& v) const = 0;
  // What the spec wants, for help texts: "a string", "Task{...}".
  virtual std::string expected() const = 0;
  virtual SpecInfo info() const { return {}; }
};

// Called on a table after its structure checked clean; adds its own diagnostics.
using PostCheck =
    std::function<void(const dsl::Value& v, const std::string& path, Diagnostics& diags)>;

// Which parts of a table admit nothing beyond what the spec lists.
enum class Sealed : std::uint8_t { None, Dict, Array, Both };

struct NumberOptions {
  std::optional<double> min;
  std::optional<double> max;
};

struct TableOptions {
  std::vector<std::pair<std::string, SpecPtr>> dict;  // named fields, in documentation order
  std::vector<SpecPtr> array;                         // each entry matches one of these
  Sealed sealed = Sealed::None;
  std::vector<std::string> optional;  // dict fields that may be absent
  PostCheck postcheck;
};

SpecPtr String();
SpecPtr Number(NumberOptions options = {});
SpecPtr Bool();
SpecPtr Enum(std::vector<std::string> values);
SpecPtr Any();  // anything but nil
SpecPtr Table(TableOptions options);
// A table built by the constructor `cls` (e.g. Task{...}), checked as Table(options).
SpecPtr Object(std::string cls, TableOptions options);

// Checks the whole tree under `root_path`; true when no error was found.
inline bool check(const Spec& spec, const dsl::Value& v, const std::string& root_path,
                  Diagnostics& diags) {
  return spec.check(v, root_path, diags);
}

// Path helpers shared by every checker: "a.b" and "a[3]" (1-based, as the paper prints them).
std::string join(const std::string& path, const std::string& key);
std::string index(const std::string& path, std::size_t i0);

}  // namespace itasc::meta
