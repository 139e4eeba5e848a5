// The iTaSC metamodel (M2), after the paper's listings 1-3 and docs/design.md (Metamodel), as meta
// specs. Every entity table is sealed: a field the metamodel does not know is a typo.
#include <cmath>

// Specs are written with designated initializers naming only what they set; GCC 12 warns about
// the fields left to their defaults, which is the point of the style.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

#include "itasc/meta/spec.hpp"
#include "itasc/model/model.hpp"

namespace itasc::model {
namespace {

using meta::Sealed;
using meta::SpecPtr;
using Dict = std::vector<std::pair<std::string, SpecPtr>>;

// Priorities are ints in the compiled model and the solver: a larger number would wrap around
// (1e300 would outrank 1).
constexpr double kMaxPriority = 2147483647.0;

// A `file://name` string.
class FileUriSpec final : public meta::Spec {
 public:
  bool check(const dsl::Value& v, const std::string& path, Diagnostics& d) const override {
    if (!v.is_string()) {
      d.error(path, "not a string but a " + std::string(v.type_name()), v.where);
      return false;
    }
    if (v.string.rfind("file://", 0) == 0 && v.string.size() > 7) return true;
    d.error(path, "not a file URI: " + v.string, v.where,
            v.string.rfind("file://", 0) == 0 ? "name the file after file://"
                                              : "write \"file://" + v.string + "\"");
    return false;
  }
  bool accepts(const dsl::Value& v) const override { return v.is_string(); }
  std::string expected() const override { return "a file URI \"file://...\""; }
  meta::SpecInfo info() const override {
    meta::SpecInfo i;
    i.kind = meta::SpecInfo::Kind::String;
    return i;
  }
};

// The first of several specs that accepts the value checks it (tasks = tasks{...} or {...}).
class EitherSpec final : public meta::Spec {
 public:
  explicit EitherSpec(std::vector<SpecPtr> specs) : specs_(std::move(specs)) {}
  bool check(const dsl::Value& v, const std::string& path, Diagnostics& d) const override {
    for (const SpecPtr& s : specs_) {
      if (s->accepts(v)) return s->check(v, path, d);
    }
    return specs_.front()->check(v, path, d);
  }
  bool accepts(const dsl::Value& v) const override {
    for (const SpecPtr& s : specs_) {
      if (s->accepts(v)) return true;
    }
    return false;
  }
  std::string expected() const override { return specs_.front()->expected(); }
  meta::SpecInfo info() const override { return specs_.front()->info(); }

 private:
  std::vector<SpecPtr> specs_;
};

SpecPtr file_uri() { return std::make_shared<FileUriSpec>(); }

Dict concat(Dict a, const Dict& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

SpecPtr list_of(SpecPtr entry) {
  return meta::Table({.array = {std::move(entry)}, .sealed = Sealed::Both});
}

// config = {"file://x.cpf", {inline = properties}, ...}; `inline_spec` checks the inline tables.
SpecPtr config_spec(SpecPtr inline_spec) {
  return meta::Table({.array = {file_uri(), std::move(inline_spec)}, .sealed = Sealed::Both});
}

void check_chain(const dsl::Value& chain, const std::string& path, Diagnostics& d) {
  for (std::size_t i = 0; i + 1 < chain.array.size(); ++i) {
    if (chain.array[i].string == chain.array[i + 1].string) {
      d.error(path,
              "identical consecutive chain segments (" + std::to_string(i + 1) + "-" +
                  std::to_string(i + 2) + ")",
              chain.array[i + 1].where,
              "two " + chain.array[i].string +
                  " in a row move along the same axis: the chain is always singular");
    }
  }
}

void check_rotation(const dsl::Value& r, const std::string& path, Diagnostics& d) {
  // KDL's order: X_x is the x component of the rotated X axis; columns are the axes.
  static const char* const names[9] = {"X_x", "Y_x", "Z_x", "X_y", "Y_y",
                                       "Z_y", "X_z", "Y_z", "Z_z"};
  double m[9];
  for (int i = 0; i < 9; ++i) m[i] = r.get(names[i])->number;
  double worst = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += m[3 * k + a] * m[3 * k + b];
      worst = std::max(worst, std::abs(dot - (a == b ? 1.0 : 0.0)));
    }
  }
  if (!(worst <= 1e-6)) {
    d.error(path,
            "not a rotation matrix: its axes are not orthonormal (largest error of R^T R - I: " +
                dsl::format_number(worst, false) + ")",
            r.where, "X_*, Y_* and Z_* are the rotated unit axes; each a column of R");
    return;
  }
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  if (det < 0) {
    d.error(path, "not a rotation matrix: determinant -1 (a reflection)", r.where,
            "flip the sign of one axis");
  }
}

void exactly_one_of(const dsl::Value& v, const std::string& path, Diagnostics& d,
                    const char* cls, const char* a, const char* b) {
  const bool ha = v.get(a) != nullptr, hb = v.get(b) != nullptr;
  if (ha && hb) {
    d.error(path, std::string(cls) + " has both " + a + " and " + b, v.where,
            std::string("give one of them"));
  } else if (!ha && !hb) {
    d.error(path, std::string(cls) + " needs " + a + " or " + b, v.where);
  }
}

SpecPtr build() {
  const SpecPtr fsm =
      meta::Object("FSM", {.dict = {{"fsm", file_uri()}}, .sealed = Sealed::Both});
  // Application, iTASC and Task share these (paper section III).
  const Dict level = {{"name", meta::String()},
                      {"uri", meta::String()},
                      {"dsl_version", meta::String()},
                      {"fsm", fsm}};
  const std::vector<std::string> level_optional = {"uri", "dsl_version", "fsm"};
  const SpecPtr plain_properties = meta::Table({});
  const Dict component = {{"type", meta::String()},
                          {"package", meta::String()},
                          {"config", config_spec(plain_properties)}};
  const std::vector<std::string> component_optional = {"package", "config"};

  const SpecPtr robot = meta::Object(
      "Robot", {.dict = concat({{"name", meta::String()}}, component),
                .sealed = Sealed::Both,
                .optional = component_optional});
  const SpecPtr object = meta::Object(
      "Object", {.dict = concat({{"name", meta::String()}}, component),
                 .sealed = Sealed::Both,
                 .optional = component_optional});

  Dict rotation_fields;
  for (const char* n : {"X_x", "Y_x", "Z_x", "X_y", "Y_y", "Z_y", "X_z", "Y_z", "Z_z"}) {
    rotation_fields.emplace_back(n, meta::Number());
  }
  const SpecPtr rotation = meta::Object(
      "Rotation", {.dict = rotation_fields, .sealed = Sealed::Both, .postcheck = check_rotation});
  const SpecPtr vector = meta::Object(
      "Vector", {.dict = {{"X", meta::Number()}, {"Y", meta::Number()}, {"Z", meta::Number()}},
                 .sealed = Sealed::Both});
  const SpecPtr frame = meta::Object(
      "Frame", {.dict = {{"M", rotation}, {"p", vector}}, .sealed = Sealed::Both});
  // A location measured at run time (the paper's "external" scene, beside the fixed Frame): the
  // driver reports it each period (itasc::RosDriver: from TF, or a geometry_msgs/PoseStamped
  // topic); `initial` is where it is until the first measurement, and for drivers that measure
  // none (the simulation).
  const SpecPtr external = meta::Object(
      "External",
      {.dict = {{"tf", meta::String()}, {"topic", meta::String()}, {"initial", frame}},
       .sealed = Sealed::Both,
       .optional = {"tf", "topic", "initial"},
       .postcheck = [](const dsl::Value& v, const std::string& p, Diagnostics& d) {
         exactly_one_of(v, p, d, "External", "tf", "topic");
         for (const char* key : {"tf", "topic"}) {
           const dsl::Value* name = v.get(key);
           if (name == nullptr || !name->is_string()) continue;
           const std::string& n = name->string;
           if (!n.empty() && n.find_first_of(" \t\n") == std::string::npos) continue;
           const bool tf = std::string_view(key) == "tf";
           d.error(meta::join(p, key),
                   std::string(key) + " names " + (tf ? "a TF frame" : "a ROS topic") +
                       ": it cannot be empty or contain white space, got \"" + n + "\"",
                   name->where,
                   tf ? "e.g. tf = \"tracker/cupboard\"" : "e.g. topic = \"/cupboard_pose\"");
         }
       }});
  const SpecPtr location = std::make_shared<EitherSpec>(std::vector<SpecPtr>{frame, external});
  const SpecPtr scene_element = meta::Object(
      "SceneElement",
      {.dict = {{"robot", meta::String()}, {"object", meta::String()}, {"location", location}},
       .sealed = Sealed::Both,
       .optional = {"robot", "object"},
       .postcheck = [](const dsl::Value& v, const std::string& p, Diagnostics& d) {
         exactly_one_of(v, p, d, "SceneElement", "robot", "object");
       }});

  const SpecPtr task_setting = meta::Object(
      "TaskSetting", {.dict = {{"task", meta::String()},
                               {"weight", meta::Number({.min = 0.0})},
                               {"priority", meta::Number({.min = 1.0, .max = kMaxPriority})},
                               {"o1", meta::String()},
                               {"o2", meta::String()},
                               {"robot", meta::String()},
                               {"transition_time", meta::Number({.min = 0.0, .max = 60.0})}},
                      .sealed = Sealed::Both,
                      .optional = {"weight", "o1", "o2", "robot", "transition_time"},
                      .postcheck = [](const dsl::Value& v, const std::string& p, Diagnostics& d) {
                        const dsl::Value* pr = v.get("priority");
                        if (pr->number != std::floor(pr->number)) {
                          d.error(meta::join(p, "priority"),
                                  "priority must be a whole number, got " +
                                      dsl::format_number(pr->number, pr->integer),
                                  pr->where, "priority 1 is the most important level");
                        }
                      }});
  const SpecPtr solver =
      meta::Object("Solver", {.dict = concat({{"name", meta::String()}}, component),
                              .sealed = Sealed::Both,
                              .optional = component_optional});

  const SpecPtr primitive =
      meta::Enum({"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"});
  const SpecPtr chain =
      meta::Table({.array = {primitive}, .sealed = Sealed::Both, .postcheck = check_chain});
  const SpecPtr vkc_properties =
      meta::Table({.dict = {{"chain", chain}}, .optional = {"chain"}});
  const SpecPtr vkc = meta::Object(
      "VKC", {.dict = {{"type", meta::String()},
                       {"package", meta::String()},
                       {"config", config_spec(vkc_properties)}},
              .sealed = Sealed::Both,
              .optional = component_optional});
  const SpecPtr cc = meta::Object(
      "CC", {.dict = component, .sealed = Sealed::Both, .optional = component_optional});
  const SpecPtr task = meta::Object(
      "Task", {.dict = concat(level, {{"vkc", vkc}, {"cc", cc}}),
               .sealed = Sealed::Both,
               .optional = concat(level_optional, {"vkc"})});
  const SpecPtr task_list = std::make_shared<EitherSpec>(std::vector<SpecPtr>{
      meta::Object("tasks", {.array = {task}, .sealed = Sealed::Both}), list_of(task)});

  const SpecPtr itasc = meta::Object(
      "iTASC", {.dict = concat(level, {{"robots", list_of(robot)},
                                       {"objects", list_of(object)},
                                       {"scene", list_of(scene_element)},
                                       {"task_settings", list_of(task_setting)},
                                       {"solver", solver},
                                       {"tasks", task_list}}),
                .sealed = Sealed::Both,
                .optional = concat(level_optional, {"objects"})});

  const SpecPtr setpoint_generator = meta::Object(
      "SetpointGenerator",
      {.dict = concat({{"name", meta::String()}, {"task", meta::String()}}, component),
       .sealed = Sealed::Both,
       .optional = component_optional});
  const SpecPtr driver = meta::Object(
      "Driver", {.dict = {{"name", meta::String()},
                          {"file", file_uri()},
                          {"type", meta::String()},
                          {"robot", meta::String()}},
                 .sealed = Sealed::Both,
                 .optional = {"file", "type"},
                 .postcheck = [](const dsl::Value& v, const std::string& p, Diagnostics& d) {
                   exactly_one_of(v, p, d, "Driver", "file", "type");
                 }});

  return meta::Object(
      "Application",
      {.dict = concat(level, {{"setpoint_generators", list_of(setpoint_generator)},
                              {"drivers", list_of(driver)},
                              {"itasc", itasc}}),
       .sealed = Sealed::Both,
       .optional = concat(level_optional, {"setpoint_generators", "drivers"})});
}

}  // namespace

const meta::Spec& application_spec() {
  static const SpecPtr spec = build();
  return *spec;
}

}  // namespace itasc::model
