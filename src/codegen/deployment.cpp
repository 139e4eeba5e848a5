#include "itasc/codegen/deployment.hpp"

#include "itasc/dsl/loader.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/kinematics/verify.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::codegen {

namespace {

using runtime::Config;
using runtime::PropertySource;
using runtime::SizeContext;

// The driver type the engine deploys a Driver entity with when its file names none.
constexpr std::string_view kDefaultDriver = "itasc::SimulationDriver";

ComponentFacts facts(const model::Component& c, std::string name, std::string path,
                     const SizeContext& sizes, Diagnostics& diags) {
  ComponentFacts f;
  f.name = std::move(name);
  f.type = c.type;
  f.path = std::move(path);
  const runtime::ComponentType* t = runtime::builtin_registry().find(c.type);
  if (t == nullptr) {
    diags.error(f.path, "no component type '" + c.type + "' in the registry", c.origin.where);
    return f;
  }
  f.specs = t->properties;
  const std::vector<PropertySource> src = config_sources(c, f.path, diags);
  f.config = runtime::check_config(f.specs, src, sizes, c.type, f.path, diags, c.origin.where);
  return f;
}

std::optional<EntityFacts> entity(const model::Model& m, model::EntityKind kind, std::size_t i,
                                  Diagnostics& diags) {
  const bool robot = kind == model::EntityKind::Robot;
  const model::Component& c = robot ? static_cast<const model::Component&>(m.robots[i])
                                    : static_cast<const model::Component&>(m.objects[i]);
  const std::string path =
      std::string(robot ? "app.itasc.robots[" : "app.itasc.objects[") + std::to_string(i + 1) + "]";
  const auto urdf = kinematics::entity_urdf(m, kind, i, diags);
  if (!urdf) return std::nullopt;
  const kinematics::KinematicModel* km = kinematics::cached_model(urdf->path, diags, robot);
  if (km == nullptr) return std::nullopt;
  SizeContext sizes;
  sizes.set("n_joints", km->nq());
  EntityFacts e;
  e.component = facts(c, m.entity_name(kind, i), path, sizes, diags);
  e.robot = robot;
  e.urdf = urdf->path;
  e.joints = km->q_names();
  e.frames = km->frame_names();
  e.root_link = e.frames.empty() ? std::string() : e.frames.front();
  if (const runtime::ConfigValue* v = e.component.config.find("root_link")) e.root_link = v->text;
  return e;
}

}  // namespace

std::vector<PropertySource> config_sources(const model::Component& c, const std::string& path,
                                           Diagnostics& diags) {
  std::vector<PropertySource> out;
  for (std::size_t i = 0; i < c.config.size(); ++i) {
    const model::ConfigSource& s = c.config[i];
    const std::string p =
        s.origin.path.empty() ? path + ".config[" + std::to_string(i + 1) + "]" : s.origin.path;
    if (s.kind == model::ConfigSource::Kind::File) {
      if (auto src = runtime::read_cpf(s.file, p, diags)) out.push_back(std::move(*src));
    } else {
      out.push_back(runtime::inline_properties(s.properties, p, diags));
    }
  }
  return out;
}

std::optional<Deployment> read_deployment(const model::Model& m, Diagnostics& diags) {
  const std::size_t errors = diags.count(Severity::Error);
  Deployment d;
  for (std::size_t i = 0; i < m.robots.size(); ++i) {
    if (auto e = entity(m, model::EntityKind::Robot, i, diags)) d.robots.push_back(std::move(*e));
  }
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    if (auto e = entity(m, model::EntityKind::Object, i, diags)) d.objects.push_back(std::move(*e));
  }
  if (diags.count(Severity::Error) > errors) return std::nullopt;

  for (std::size_t ti = 0; ti < m.tasks.size(); ++ti) {
    const model::Task& mt = m.tasks[ti];
    const std::string path = "app.itasc.tasks[" + std::to_string(ti + 1) + "]";
    TaskFacts t;
    if (mt.vkc) {
      t.vkc = facts(*mt.vkc, mt.name, path + ".vkc", {}, diags);
      for (model::ChainPrimitive p : mt.vkc->chain) t.chain.emplace_back(model::to_string(p));
      if (t.chain.empty()) {
        for (const std::string& s : t.vkc->config.texts("chain")) t.chain.push_back(s);
      }
      t.outputs = static_cast<int>(t.chain.size());
    } else {
      const model::TaskSetting& st = m.task_settings[mt.setting];
      if (st.robot && st.robot->index < d.robots.size()) {
        t.outputs = static_cast<int>(d.robots[st.robot->index].joints.size());
      }
    }
    SizeContext sizes;
    sizes.set("n_outputs", t.outputs);
    t.cc = facts(mt.cc, mt.name, path + ".cc", sizes, diags);
    d.tasks.push_back(std::move(t));
  }
  for (std::size_t gi = 0; gi < m.setpoint_generators.size(); ++gi) {
    const model::SetpointGenerator& g = m.setpoint_generators[gi];
    SizeContext sizes;
    if (g.task.index < d.tasks.size()) sizes.set("n_outputs", d.tasks[g.task.index].outputs);
    d.generators.push_back(
        facts(g, g.name, "app.setpoint_generators[" + std::to_string(gi + 1) + "]", sizes, diags));
  }
  d.solver = facts(m.solver, m.solver.name, "app.itasc.solver", {}, diags);

  // A Driver entity is a type, or a Lua file of properties (its `type` among them).
  for (std::size_t di = 0; di < m.drivers.size(); ++di) {
    const model::Driver& md = m.drivers[di];
    ComponentFacts f;
    f.name = md.name;
    f.path = "app.drivers[" + std::to_string(di + 1) + "]";
    std::vector<PropertySource> src;
    if (!md.file.empty()) {
      auto loaded = dsl::load_model(md.file, {}, diags);
      if (!loaded) continue;
      src.push_back(runtime::inline_properties(loaded->root, f.path + ".file", diags));
      src.back().origin = md.file;
    }
    std::string type = md.type;
    for (const PropertySource& s : src) {
      for (const runtime::PropertyNode& p : s.properties) {
        if (type.empty() && p.name == "type" && p.kind == runtime::PropertyNode::Kind::Text) {
          type = p.text;
        }
      }
    }
    if (type.empty()) type = kDefaultDriver;
    const runtime::ComponentType* t = runtime::builtin_registry().find(type);
    if (t == nullptr || t->kind != model::ComponentKind::Driver) {
      // itasc run drives such a robot with the built-in simulation; its properties are the
      // simulation's.
      t = runtime::builtin_registry().find(kDefaultDriver);
    }
    f.type = type;
    f.specs = t->properties;
    f.config = runtime::check_config(f.specs, src, {}, type, f.path, diags, md.origin.where);
    d.drivers.push_back(std::move(f));
  }
  if (diags.count(Severity::Error) > errors) return std::nullopt;
  return d;
}

}  // namespace itasc::codegen
