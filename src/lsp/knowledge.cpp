#include "knowledge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>

#include "itasc/meta/spec.hpp"
#include "itasc/model/catalog.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::lsp {

namespace {

// What a field means, in a sentence (hover). "Ctor.field" first, then the field alone.
const std::map<std::string, std::string>& meanings() {
  static const std::map<std::string, std::string> m = {
      {"name",
       "The entity's name: unique across the whole model; references (task, robot, object, o1/o2) "
       "use it."},
      {"uri", "An identifier of the level (informational)."},
      {"dsl_version",
       "The iTaSC metamodel version the model is written for (current: 0.1); another version is a "
       "warning."},
      {"fsm", "The level's statechart: FSM{fsm = \"file://...\"}, an rFSM file next to the model."},
      {"FSM.fsm", "The statechart file, as file://name relative to this model file's folder."},
      {"type", "The component type, a key of the registry (e.g. iTaSC::CC_sixDof_pff)."},
      {"package", "The package the component came from in the original iTaSC (informational)."},
      {"config",
       "Property files (file://x.cpf, Orocos XML) and inline tables of properties, applied in "
       "order; a later one overrides."},
      {"setpoint_generators",
       "The application's setpoint generators: SetpointGenerator{...} entries."},
      {"drivers",
       "The application's drivers: Driver{...}, one per robot; its type chooses simulation, MuJoCo "
       "or ROS."},
      {"itasc",
       "The composite task: iTASC{...} (robots, objects, scene, task settings, solver, tasks)."},
      {"robots", "The robots: Robot{...} entries, each from its URDF."},
      {"objects",
       "The objects: Object{...} entries (no controlled joints; a drawer's joint moves when "
       "pulled)."},
      {"scene", "Where each robot and object stands: SceneElement{...}, one per entity."},
      {"task_settings",
       "How each task runs: TaskSetting{...}, one per task (priority, weight, frames)."},
      {"solver",
       "The solver: Solver{name, type} (iTaSC::WDLSPriorVelSolver or itasc::HQPVelSolver)."},
      {"tasks", "The tasks: tasks{Task{...}, ...}."},
      {"vkc",
       "The virtual kinematic chain between o1 and o2: VKC{type, config = {..., {chain = {...}}}}. "
       "Absent for joint-space tasks."},
      {"cc",
       "The constraint controller: CC{type, config}; it selects the outputs and imposes their "
       "desired velocity."},
      {"SetpointGenerator.task", "The task whose outputs this generator sets."},
      {"TaskSetting.task", "The task this setting applies to."},
      {"Driver.robot", "The robot this driver connects to."},
      {"Driver.file", "A driver file (file://x.lua) returning the driver's type and properties."},
      {"SceneElement.robot", "The robot this element places."},
      {"SceneElement.object", "The object this element places."},
      {"TaskSetting.robot", "The robot of a joint-space task (no o1/o2)."},
      {"location", "The entity's pose in the world: Frame{M = Rotation{...}, p = Vector{...}}."},
      {"weight",
       "The task's weight within its priority level (>= 0; 0 switches the task off); multiplies "
       "the CC's per-output weights."},
      {"priority",
       "The task's priority level: a whole number, 1 the most important; a lower level only uses "
       "the freedom higher ones leave."},
      {"o1", "The chain's first frame, entity.frame (e.g. upper_drawer.handle)."},
      {"o2", "The chain's last frame, entity.frame (e.g. pr2.r_gripper_tool_frame)."},
      {"M",
       "The rotation: Rotation{X_x, Y_x, Z_x, X_y, ...}, columns the entity's axes in world "
       "coordinates."},
      {"p", "The position: Vector{X, Y, Z} in metres."},
      {"chain",
       "The VKC's primitives from o1 to o2, one feature coordinate each: TransX TransY TransZ RotX "
       "RotY RotZ."},
  };
  return m;
}

void walk(const meta::Spec& spec, std::map<std::string, ConstructorInfo>& out,
          std::map<std::pair<std::string, std::string>, std::string>& field_ctor,
          std::set<const meta::Spec*>& seen) {
  if (!seen.insert(&spec).second) return;
  const meta::SpecInfo info = spec.info();
  if (info.table == nullptr) return;
  if (info.kind == meta::SpecInfo::Kind::Object && !out.contains(info.cls)) {
    ConstructorInfo c;
    c.name = info.cls;
    for (const auto& [key, field] : info.table->dict) {
      FieldInfo f;
      f.name = key;
      f.expected = field->expected();
      f.optional = std::find(info.table->optional.begin(), info.table->optional.end(), key) !=
                   info.table->optional.end();
      const auto& m = meanings();
      if (auto it = m.find(info.cls + "." + key); it != m.end()) {
        f.meaning = it->second;
      } else if (auto jt = m.find(key); jt != m.end()) {
        f.meaning = jt->second;
      }
      c.fields.push_back(f);
      const meta::SpecInfo fi = field->info();
      if (fi.kind == meta::SpecInfo::Kind::Object) field_ctor[{info.cls, key}] = fi.cls;
    }
    out[info.cls] = c;
  }
  for (const auto& [key, field] : info.table->dict) walk(*field, out, field_ctor, seen);
  for (const meta::SpecPtr& e : info.table->array) walk(*e, out, field_ctor, seen);
}

struct Tables {
  std::map<std::string, ConstructorInfo> ctors;
  std::map<std::pair<std::string, std::string>, std::string> field_ctor;
};

const Tables& tables() {
  static const Tables t = [] {
    Tables t;
    std::set<const meta::Spec*> seen;
    walk(model::application_spec(), t.ctors, t.field_ctor, seen);
    // iTaSC is the paper's other spelling of iTASC.
    if (t.ctors.contains("iTASC")) {
      ConstructorInfo alias = t.ctors.at("iTASC");
      alias.name = "iTaSC";
      t.ctors["iTaSC"] = alias;
    }
    return t;
  }();
  return t;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

const std::map<std::string, ConstructorInfo>& constructors() { return tables().ctors; }

std::string field_constructor(const std::string& ctor, const std::string& field) {
  const auto& fc = tables().field_ctor;
  auto it = fc.find({ctor == "iTaSC" ? "iTASC" : ctor, field});
  return it == fc.end() ? "" : it->second;
}

std::vector<const runtime::ComponentType*> component_types_for(const std::string& ctor) {
  std::vector<const runtime::ComponentType*> out;
  for (const runtime::ComponentType& t : runtime::builtin_registry().types()) {
    if (ctor.empty() || model::constructor_of(t.kind) == ctor) out.push_back(&t);
  }
  return out;
}

const runtime::ComponentType* component_type(const std::string& name) {
  return runtime::builtin_registry().find(name);
}

std::string default_text(const runtime::PropertySpec& p) {
  if (p.required) return "required";
  if (!p.has_default) return "none";
  if (!p.default_text.empty()) return p.default_text;
  if (p.type == runtime::ValueType::Boolean) return p.default_bool ? "true" : "false";
  return number(p.default_real);
}

std::string range_text(const runtime::PropertySpec& p) {
  std::string range;
  if (std::isfinite(p.min) || std::isfinite(p.max)) {
    range = (std::isfinite(p.min) ? number(p.min) : "-inf") + " .. " +
            (std::isfinite(p.max) ? number(p.max) : "inf");
  }
  for (const std::string& c : p.choices) range += (range.empty() ? "" : ", ") + c;
  return range;
}

std::string describe_type(const runtime::ComponentType& t) {
  std::string md = "**" + t.name + "** (" + std::string(model::constructor_of(t.kind)) + ")\n\n" +
                   t.description + "\n";
  if (!t.properties.empty()) md += "\n| property | type | default | range |\n|---|---|---|---|\n";
  for (const runtime::PropertySpec& p : t.properties) {
    md += "| `" + p.name + "` | " + std::string(runtime::value_type_name(p.type)) + " | " +
          default_text(p) + " | " + range_text(p) + " |\n";
  }
  return md;
}

std::string property_summary(const runtime::PropertySpec& p) {
  std::string s(runtime::value_type_name(p.type));
  const std::string def = default_text(p);
  s += def == "required" ? ", required" : def == "none" ? ", optional" : ", default " + def;
  if (const std::string r = range_text(p); !r.empty()) s += ", " + r;
  return s;
}

std::string describe_property(const runtime::ComponentType& t, const runtime::PropertySpec& p) {
  std::string md = "**" + p.name + "** of `" + t.name + "`: " + property_summary(p);
  if (!p.doc.empty()) md += "\n\n" + p.doc;
  return md;
}

std::string cpf_element(const runtime::PropertySpec& p) {
  const std::string def = default_text(p);
  const std::string value = def == "required" || def == "none" ? "" : def;
  auto simple = [](const std::string& name, std::string_view type, const std::string& v) {
    return "<simple name=\"" + name + "\" type=\"" + std::string(type) + "\"><value>" + v +
           "</value></simple>";
  };
  switch (p.type) {
    case runtime::ValueType::RealArray:
      return "<struct name=\"" + p.name + "\" type=\"array\">" +
             simple("Element0", "double", value) + "</struct>";
    case runtime::ValueType::IntegerArray:
      return "<struct name=\"" + p.name + "\" type=\"array\">" + simple("Element0", "int", value) +
             "</struct>";
    case runtime::ValueType::TextArray:
      return "<struct name=\"" + p.name + "\" type=\"array\">" +
             simple("Element0", "string", value) + "</struct>";
    case runtime::ValueType::RealMap:
      return "<struct name=\"" + p.name + "\" type=\"PropertyBag\"></struct>";
    default:
      return simple(p.name, runtime::value_type_name(p.type), value);
  }
}

const std::vector<std::string>& chain_primitives() {
  static const std::vector<std::string> p = {"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"};
  return p;
}

}  // namespace itasc::lsp
