// Engine::deploy(): the Deployment built step by step (entities, scene, driver, priorities,
// tasks, generators, solver, the driver's context, events, the problem's layout), each step a
// named function reporting what it finds wrong; then the Data sized for it, the component
// instances handed to it, and the statecharts loaded.
#include "engine_impl.hpp"
#include "model_frames.hpp"

namespace itasc::runtime {

namespace {

// Sizes the dense solver can hold (a model asking for more gets a diagnostic with the limit, not
// an allocation failure): its matrices grow with joints x rows, and every task has its rows in
// every priority level, so that a statechart can move it without reallocating.
constexpr int kMaxJoints = 1000;
constexpr long long kMaxSolverRows = 10000;

using FrameAt = Deployment::FrameAt;

std::string entity_path(model::EntityKind k, std::size_t i) {
  return k == model::EntityKind::Robot ? "app.itasc.robots[" + std::to_string(i + 1) + "]"
                                       : "app.itasc.objects[" + std::to_string(i + 1) + "]";
}

// Applies named joint positions; unknown names are diagnostics with a did-you-mean.
void apply_positions(const kin::KinematicModel& km, const ConfigValue& v, Eigen::VectorXd& q,
                     Diagnostics& diags, bool within_limits = true) {
  const std::vector<std::string> names = km.q_names();
  for (std::size_t k = 0; k < v.texts.size(); ++k) {
    int idx = -1;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == v.texts[k]) idx = static_cast<int>(i);
    }
    if (idx < 0) {
      diags.error(v.model_path, "no moving joint '" + v.texts[k] + "' in " + km.name(), v.where,
                  did_you_mean(v.texts[k], names));
      continue;
    }
    const double lo = km.lower_limits()[idx], hi = km.upper_limits()[idx];
    if (within_limits && (v.reals[k] < lo || v.reals[k] > hi)) {
      diags.error(v.model_path,
                  "initial position " + std::to_string(v.reals[k]) + " of joint '" + v.texts[k] +
                      "' is outside its limits [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "]",
                  v.where);
      continue;
    }
    q[idx] = v.reals[k];
  }
}

// Builds the Deployment. The component instances (stateful: they go to the Data) are made here
// too, since a controller's instance says how its rows are laid out (sparse_rows()).
struct Deployer {
  Deployer(const model::Model& model, const Registry& registry, const DeployOptions& opts,
           Diagnostics& d, Deployment& deployment)
      : m(model),
        reg(registry),
        options(opts),
        diags(d),
        D(deployment),
        errors_before(d.count(Severity::Error)) {}
  const model::Model& m;
  const Registry& reg;
  const DeployOptions& options;
  Diagnostics& diags;
  Deployment& D;
  std::size_t errors_before = 0;
  std::vector<double> joint_weight;  // per robot joint
  int n_obj = 0;
  std::size_t first_object = 0;  // entity index of the first object
  std::vector<std::unique_ptr<ConstraintController>> controllers;  // per task
  std::vector<std::unique_ptr<SetpointGenerator>> generators;      // per generator
  const ComponentType* solver_type = nullptr;
  Config solver_cfg;

  bool new_errors() const { return diags.count(Severity::Error) > errors_before; }

  std::vector<PropertySource> sources(const model::Component& c, const std::string& path) {
    std::vector<PropertySource> out;
    for (std::size_t i = 0; i < c.config.size(); ++i) {
      const model::ConfigSource& s = c.config[i];
      const std::string p =
          s.origin.path.empty() ? path + ".config[" + std::to_string(i + 1) + "]" : s.origin.path;
      if (s.kind == model::ConfigSource::Kind::File) {
        if (auto src = read_cpf(s.file, p, diags)) out.push_back(std::move(*src));
      } else {
        out.push_back(inline_properties(s.properties, p, diags));
      }
    }
    return out;
  }

  const ComponentType* type(std::string_view name, model::ComponentKind kind,
                            const std::string& path, const SourceRegion& where) {
    const ComponentType* t = reg.find(name);
    if (t && t->kind == kind) return t;
    diags.error(path,
                "no " + std::string(model::constructor_of(kind)) + " type '" + std::string(name) +
                    "' in the component registry",
                where, did_you_mean(name, reg.names(kind)));
    return nullptr;
  }

  int entity_of(model::EntityKind k, std::size_t i) const {
    return static_cast<int>(k == model::EntityKind::Robot ? i : first_object + i);
  }

  int intern(const std::string& e) {
    for (std::size_t i = 0; i < D.event_names.size(); ++i) {
      if (D.event_names[i] == e) return static_cast<int>(i);
    }
    D.event_names.push_back(e);
    return static_cast<int>(D.event_names.size()) - 1;
  }

  void add_entity(const model::Component& c, const std::string& name, bool robot,
                  const std::string& path);
  bool add_entities();
  void place_scene();
  void choose_driver();
  void add_priorities();
  void add_task(std::size_t ti);
  void add_generator(std::size_t gi);
  void check_solver();
  void build_driver_context();
  bool check_problem_size();
  void intern_events();
  void lay_out_problem();
};

// One robot or object: its URDF, configuration, placement link and, for robots, its joints'
// names, limits and weights.
void Deployer::add_entity(const model::Component& c, const std::string& name, bool robot,
                          const std::string& path) {
  const ComponentType* t =
      type(c.type, robot ? model::ComponentKind::Robot : model::ComponentKind::Object, path,
           c.type_origin.where.known() ? c.type_origin.where : c.origin.where);
  std::vector<PropertySource> src = sources(c, path);
  // Size of per-joint properties: known once the URDF is loaded; check urdf first.
  SizeContext sizes;
  std::optional<std::string_view> urdf_uri;
  for (const PropertySource& s : src) {
    for (const PropertyNode& p : s.properties) {
      if (p.name == "urdf" && p.kind == PropertyNode::Kind::Text) urdf_uri = p.text;
    }
  }
  const std::optional<std::string> urdf = kin::urdf_for_entity(
      // A Model built in code (generated programs) has no catalog's URDF: the registry's.
      !c.shipped_urdf.empty() ? c.shipped_urdf : (t != nullptr ? t->urdf : std::string()), urdf_uri,
      m.base_dir);
  if (!urdf) {
    diags.error(path,
                "no URDF for " + name + ": type '" + c.type +
                    "' ships none and its config has no urdf property",
                c.origin.where, "add a config entry {urdf = \"file://my_robot.urdf\"}");
    return;
  }
  const kin::KinematicModel* km = kin::cached_model(*urdf, diags, robot);
  if (!km) return;
  sizes.set("n_joints", km->nq());
  Config cfg =
      t ? check_config(t->properties, src, sizes, c.type, path, diags, c.origin.where) : Config{};
  Deployment::Entity e;
  e.name = name;
  e.robot = robot;
  e.urdf = *urdf;
  e.model = *km;
  e.initial = e.model.initial_configuration();
  if (const ConfigValue* v = cfg.find("frames")) {
    (void)add_model_frames(*v, e.model, *urdf, diags);  // (tracing) reported where written
  }
  if (const ConfigValue* v = cfg.find("initial_configuration")) {
    apply_positions(e.model, *v, e.initial, diags);
  }
  if (!robot && t) e.carried = cfg.boolean("carried");
  if (const ConfigValue* v = cfg.find("root_link")) {
    const auto f = e.model.frame_index(v->text);
    if (!f) {
      diags.error(v->model_path, "no link '" + v->text + "' in " + *urdf, v->where,
                  did_you_mean(v->text, e.model.frame_names()));
    } else if (e.model.frame_motion(*f) >= 0) {
      diags.error(v->model_path,
                  "root_link '" + v->text + "' moves with joints of " + e.model.name() +
                      "; it must be rigidly attached to the root",
                  v->where);
    } else {
      e.root_link = *f;
    }
  }
  if (robot) {
    e.offset = D.n;
    D.n += e.model.nq();
    const double scale = t ? cfg.real("velocity_limit_scale") : 1.0;
    std::vector<double> jw(e.model.nq(), 1.0);
    if (const auto a = cfg.reals("joint_weight"); a.size() == jw.size()) {
      std::copy(a.begin(), a.end(), jw.begin());
    }
    if (const ConfigValue* v = cfg.find("joint_weights")) {
      Eigen::VectorXd tmp = Eigen::Map<const Eigen::VectorXd>(jw.data(), e.model.nq());
      apply_positions(e.model, *v, tmp, diags, /*within_limits=*/false);
      std::copy(tmp.data(), tmp.data() + tmp.size(), jw.begin());
    }
    const std::span<const double> accel = cfg.reals("acceleration_limit");
    const std::vector<std::string> q_names = e.model.q_names();  // once: q_names() copies
    for (int i = 0; i < e.model.nq(); ++i) {
      D.joint_names.push_back(name + "." + q_names[i]);
      D.lower.push_back(e.model.lower_limits()[i]);
      D.upper.push_back(e.model.upper_limits()[i]);
      D.vmax.push_back(e.model.velocity_limits()[i] * (t ? scale : 1.0));
      D.amax.push_back(accel.size() == static_cast<std::size_t>(e.model.nq())
                           ? accel[static_cast<std::size_t>(i)]
                           : kDefaultAccelerationPerVelocity * D.vmax.back());
      joint_weight.push_back(jw[i]);
    }
  } else {
    e.offset = n_obj;
    n_obj += e.model.nq();
    const std::vector<std::string> q_names = e.model.q_names();
    for (int i = 0; i < e.model.nq(); ++i) D.object_joint_names.push_back(name + "." + q_names[i]);
  }
  D.entities.push_back(std::move(e));
}

// Robots, then objects; false when the solver would have nothing (or too much) to move.
bool Deployer::add_entities() {
  for (std::size_t i = 0; i < m.robots.size(); ++i) {
    add_entity(m.robots[i], m.robots[i].name, true, entity_path(model::EntityKind::Robot, i));
  }
  first_object = D.entities.size();
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    add_entity(m.objects[i], m.objects[i].name, false, entity_path(model::EntityKind::Object, i));
  }
  if (new_errors()) return false;
  const SourceRegion where = m.robots.empty() ? m.itasc.origin.where : m.robots[0].origin.where;
  const std::string path = m.robots.empty() ? "app.itasc.robots" : "app.itasc.robots[1]";
  if (D.n == 0) {
    diags.error(path, "no robot of the model has a moving joint: the solver has nothing to move",
                where,
                "a Robot's URDF needs revolute, continuous or prismatic joints; a thing that "
                "does not move is an Object");
    return false;
  }
  if (D.n > kMaxJoints) {
    diags.error(path,
                "the robots have " + std::to_string(D.n) + " moving joints, above the limit of " +
                    std::to_string(kMaxJoints) +
                    " (the dense solver's matrices grow with their square)",
                where);
    return false;
  }
  return true;
}

// Where the scene puts each entity: world <- root_link, and the URDF root's pose from it.
void Deployer::place_scene() {
  for (const model::ScenePlacement& s : m.scene) {
    Deployment::Entity& e = D.entities[entity_of(s.entity.kind, s.entity.index)];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = s.rotation[3 * r + c];
      T.translation()[r] = s.position[r];
    }
    e.world_T_root = T;
    e.location = T;
    Eigen::Isometry3d link_T_root = Eigen::Isometry3d::Identity();
    if (e.root_link > 0) {
      // The placed link is rigidly attached to the root: world_T_root = T * (root_T_link)^-1.
      kin::Data tmp(e.model);
      (void)kin::forward_kinematics(e.model, tmp, e.initial);  // sized by the model: cannot fail
      link_T_root = kin::frame_pose(tmp, e.root_link).inverse();
      e.world_T_root = T * link_T_root;
    }
    if (s.external) {
      // (ros, added) Located by the driver from here on; the Frame above is its `initial`.
      D.externals.push_back(
          {entity_of(s.entity.kind, s.entity.index), link_T_root, s.external->has_initial});
      D.context.external_frames.push_back(
          {e.name, s.external->source == model::ScenePlacement::External::Source::Tf,
           s.external->name, s.location_origin.path, s.external->has_initial,
           s.location_origin.where});
    }
  }
}

// Period and driver: the type the Driver entity names, its properties checked against that
// type's entry. The first Driver entity is the one make_driver() builds.
void Deployer::choose_driver() {
  D.period = options.period > 0.0 ? options.period : 0.0;
  for (std::size_t di = 0; di < m.drivers.size(); ++di) {
    const model::Driver& d = m.drivers[di];
    const std::string path = "app.drivers[" + std::to_string(di + 1) + "]";
    std::vector<PropertySource> src;
    std::string type_name = d.type;
    SourceRegion type_where = d.type_origin.where.known() ? d.type_origin.where : d.origin.where;
    if (!d.file.empty()) {
      dsl::LoadOptions lo;
      auto loaded = dsl::load_model(d.file, lo, diags);
      if (!loaded) continue;
      src.push_back(inline_properties(loaded->root, path + ".file", diags));
      src.back().origin = d.file;
      for (const PropertyNode& n : src.back().properties) {
        if (n.name == kDriverTypeProperty && n.kind == PropertyNode::Kind::Text) {
          type_name = n.text;
          type_where = n.where;
        }
      }
      if (type_name.empty()) {
        diags.error(path + ".file", "driver file " + d.file + " names no driver type",
                    src.back().where,
                    "add type = \"" + options.fallback_driver + "\" (or another Driver type)");
        continue;
      }
    }
    const ComponentType* t = type(type_name, model::ComponentKind::Driver, path, type_where);
    if (!t) continue;
    Config cfg = check_config(t->properties, src, {}, type_name, path, diags, d.origin.where);
    if (cfg.given(kDriverRobotProperty) && cfg.text(kDriverRobotProperty) != d.robot.name) {
      diags.error(path + ".robot",
                  "driver file says robot '" + cfg.text(kDriverRobotProperty) +
                      "' but the model's Driver says '" + d.robot.name + "'",
                  cfg.find(kDriverRobotProperty)->where);
    }
    if (D.period == 0.0 && cfg.given(kDriverPeriodProperty)) {
      D.period = cfg.real(kDriverPeriodProperty);
    }
    if (!D.driver_type) {
      D.driver_type = t;
      D.driver_config = std::move(cfg);
      D.context.name = d.name;
      D.context.path = path;
      D.context.robot = static_cast<int>(d.robot.index);
    }
  }
  if (!D.driver_type && !options.fallback_driver.empty()) {
    D.driver_type = reg.find(options.fallback_driver);
    if (D.driver_type && D.driver_type->kind == model::ComponentKind::Driver) {
      D.driver_config = check_config(D.driver_type->properties, {}, {}, options.fallback_driver,
                                     "app.drivers", diags);
      D.context.name = "simulation";
      D.context.path = "app.drivers";
    } else {
      D.driver_type = nullptr;
    }
  }
  if (D.period == 0.0) D.period = 0.001;
  for (const Deployment::Entity& e : D.entities) {
    if (e.robot) continue;
    for (int i = 0; i < e.model.nq(); ++i) {
      D.object_lower.push_back(e.model.lower_limits()[i]);
      D.object_upper.push_back(e.model.upper_limits()[i]);
      D.object_initial.push_back(
          std::clamp(e.initial[i], D.object_lower.back(), D.object_upper.back()));
    }
  }
}

// The TaskSettings' priorities, sorted and unique: solver levels.
void Deployer::add_priorities() {
  for (const model::TaskSetting& s : m.task_settings) D.priorities.push_back(s.priority);
  std::sort(D.priorities.begin(), D.priorities.end());
  D.priorities.erase(std::unique(D.priorities.begin(), D.priorities.end()), D.priorities.end());
  if (D.priorities.empty()) D.priorities.push_back(1);
}

// A task: its CC type and configuration, its VKC and frames (feature space) or robot (joint
// space), its convergence tolerance. Left out after an error; the others are still checked, so
// that one run reports every property written wrong.
void Deployer::add_task(std::size_t ti) {
  const model::Task& mt = m.tasks[ti];
  const model::TaskSetting& st = m.task_settings[mt.setting];
  const std::string path = "app.itasc.tasks[" + std::to_string(ti + 1) + "]";
  Deployment::Task t;
  t.name = mt.name;
  t.path = path;
  t.weight = st.weight;
  t.priority = st.priority;
  t.transition_time = st.transition_time;
  t.level =
      static_cast<int>(std::lower_bound(D.priorities.begin(), D.priorities.end(), st.priority) -
                       D.priorities.begin());
  t.cc_type = type(mt.cc.type, model::ComponentKind::ConstraintController, path + ".cc",
                   mt.cc.type_origin.where.known() ? mt.cc.type_origin.where : mt.cc.origin.where);
  if (!t.cc_type) return;
  t.feature = t.cc_type->space == OutputSpace::Feature;
  if (t.feature) {
    if (!mt.vkc || !st.o1 || !st.o2) {
      diags.error(path,
                  "task '" + mt.name + "' uses " + mt.cc.type +
                      ", which constrains feature coordinates: it needs a VKC and a "
                      "TaskSetting with o1 and o2",
                  mt.origin.where);
      return;
    }
    const ComponentType* vt =
        type(mt.vkc->type, model::ComponentKind::Vkc, path + ".vkc", mt.vkc->origin.where);
    std::vector<PropertySource> vsrc = sources(*mt.vkc, path + ".vkc");
    Config vcfg = vt ? check_config(vt->properties, vsrc, {}, mt.vkc->type, path + ".vkc", diags,
                                    mt.vkc->origin.where)
                     : Config{};
    std::vector<kin::Primitive> chain;
    for (model::ChainPrimitive p : mt.vkc->chain) {
      chain.push_back(*kin::parse_primitive(model::to_string(p)));
    }
    if (chain.empty()) {
      for (const std::string& s : vcfg.texts("chain")) {
        if (auto p = kin::parse_primitive(s)) chain.push_back(*p);
      }
    }
    t.vkc = kin::Vkc::create(chain);
    if (!t.vkc) {
      diags.error(path + ".vkc",
                  "task '" + mt.name + "' has no usable VKC chain (1 to " +
                      std::to_string(kin::kMaxVkcDof) + " primitives)",
                  mt.vkc->origin.where);
      return;
    }
    if (vcfg.find("svd_threshold")) t.svd_threshold = vcfg.real("svd_threshold");
    t.m = t.vkc->dof();
    auto frame_at = [&](const model::FrameRef& f) -> FrameAt {
      const int ei = entity_of(f.entity.kind, f.entity.index);
      const auto idx = D.entities[ei].model.frame_index(f.frame);
      if (!idx) {
        diags.error(
            f.entity.origin.path, "failed to resolve frame " + f.entity.name + "." + f.frame,
            f.entity.origin.where, did_you_mean(f.frame, D.entities[ei].model.frame_names()));
        return {};
      }
      return {ei, *idx};
    };
    t.o1 = frame_at(*st.o1);
    t.o2 = frame_at(*st.o2);
    if (t.o1.entity < 0 || t.o2.entity < 0) return;
  } else {
    if (!st.robot) {
      diags.error(path,
                  "task '" + mt.name + "' uses " + mt.cc.type +
                      ", which constrains the joints of a robot: its TaskSetting needs "
                      "robot = \"...\"",
                  st.origin.where);
      return;
    }
    t.robot = static_cast<int>(st.robot->index);
    t.m = D.entities[t.robot].model.nq();
    if (t.m == 0) {
      diags.error(st.robot->origin.path,
                  "task '" + mt.name + "' constrains the joints of robot '" + st.robot->name +
                      "', which has no moving joints",
                  st.robot->origin.where);
      return;
    }
  }
  SizeContext sizes;
  sizes.set("n_outputs", t.m);
  std::vector<PropertySource> src = sources(mt.cc, path + ".cc");
  Config cfg = check_config(t.cc_type->properties, src, sizes, mt.cc.type, path + ".cc", diags,
                            mt.cc.origin.where);
  DeployContext ctx;
  ctx.name = mt.name;
  ctx.path = path + ".cc";
  ctx.diags = &diags;
  ctx.where = mt.cc.origin.where;
  if (t.feature) {
    ctx.vkc = &*t.vkc;
    for (kin::Primitive p : t.vkc->chain()) ctx.coordinates.emplace_back(kin::primitive_name(p));
  }
  ctx.outputs = t.m;
  ctx.period = D.period;
  if (!t.feature) {
    const Deployment::Entity& e = D.entities[t.robot];
    for (int i = 0; i < t.m; ++i) {
      ctx.lower.push_back(D.lower[e.offset + i]);
      ctx.upper.push_back(D.upper[e.offset + i]);
      ctx.velocity.push_back(D.vmax[e.offset + i]);
    }
  }
  std::unique_ptr<ConstraintController> cc = t.cc_type->make_controller(cfg, ctx);
  if (!cc) return;  // the factory said why
  t.sparse = cc->sparse_rows();
  if (t.cc_type->tolerance) t.tolerance = t.cc_type->tolerance(cfg);
  D.tasks.push_back(std::move(t));
  controllers.push_back(std::move(cc));
}

// A setpoint generator feeding one task (of the tasks deployed).
void Deployer::add_generator(std::size_t gi) {
  const model::SetpointGenerator& mg = m.setpoint_generators[gi];
  const std::string path = "app.setpoint_generators[" + std::to_string(gi + 1) + "]";
  const ComponentType* t =
      type(mg.type, model::ComponentKind::SetpointGenerator, path,
           mg.type_origin.where.known() ? mg.type_origin.where : mg.origin.where);
  const int ti = D.find_task(mg.task.name);
  if (!t || ti < 0) return;
  Deployment::Task& task = D.tasks[ti];
  SizeContext sizes;
  sizes.set("n_outputs", task.m);
  std::vector<PropertySource> src = sources(mg, path);
  Config cfg = check_config(t->properties, src, sizes, mg.type, path, diags, mg.origin.where);
  for (const char* count : {"num_axes", "num_outputs"}) {
    if (const ConfigValue* v = cfg.find(count); v && v->integer != task.m) {
      diags.error(v->model_path,
                  std::string(count) + " is " + std::to_string(v->integer) + " but task '" +
                      task.name + "' has " + std::to_string(task.m) + " outputs",
                  v->where);
    }
  }
  if (task.generator >= 0) {
    diags.error(path + ".task",
                "task '" + task.name + "' is already fed by setpoint generator '" +
                    D.generators[task.generator].name + "'",
                mg.task.origin.where);
    return;
  }
  if (new_errors()) return;
  DeployContext ctx;
  ctx.name = mg.name;
  ctx.path = path;
  ctx.outputs = task.m;
  ctx.diags = &diags;
  ctx.where = mg.origin.where;
  if (task.feature) {
    ctx.vkc = &*task.vkc;
    for (kin::Primitive p : task.vkc->chain()) ctx.coordinates.emplace_back(kin::primitive_name(p));
  }
  std::unique_ptr<SetpointGenerator> made = t->make_generator(cfg, ctx);
  if (!made) return;  // the factory said why
  Deployment::Generator g;
  g.name = mg.name;
  g.task = ti;
  task.generator = static_cast<int>(D.generators.size());
  D.generators.push_back(std::move(g));
  generators.push_back(std::move(made));
}

// The solver's type and parameters (its config), checked with the rest; built with the Data.
void Deployer::check_solver() {
  const model::Solver& ms = m.solver;
  solver_type = type(ms.type, model::ComponentKind::Solver, "app.itasc.solver",
                     ms.type_origin.where.known() ? ms.type_origin.where : ms.origin.where);
  if (solver_type) {
    solver_cfg = check_config(solver_type->properties, sources(ms, "app.itasc.solver"), {}, ms.type,
                              "app.itasc.solver", diags, ms.origin.where);
  }
}

// The scene as a driver sees it: entities, joints, the frames of every task and entity root, and
// the graspable pairs (a robot frame and an object frame of one task, the object frame moved by
// an object joint: a drawer's prismatic one or a door's revolute one).
void Deployer::build_driver_context() {
  DriverContext& c = D.context;
  c.model = &m;
  c.period = D.period;
  c.joint_names = D.joint_names;
  c.object_joint_names = D.object_joint_names;
  for (const Deployment::Entity& e : D.entities) {
    SceneEntity s;
    s.name = e.name;
    s.robot = e.robot;
    s.urdf = e.urdf;
    s.root_link = e.model.frame_names()[static_cast<std::size_t>(e.root_link)];
    s.location = e.location;
    s.offset = e.offset;
    for (int i = 0; i < e.model.nq(); ++i) {
      SceneJoint j;
      j.name = e.model.q_names()[static_cast<std::size_t>(i)];
      j.lower = e.model.lower_limits()[i];
      j.upper = e.model.upper_limits()[i];
      j.velocity_limit = e.model.velocity_limits()[i];
      j.revolute = e.model.q_joint(i).type != kin::JointType::Prismatic;
      j.initial = e.initial[i];
      s.joints.push_back(std::move(j));
    }
    c.entities.push_back(std::move(s));
  }
  auto frame = [&](FrameAt f) {
    for (std::size_t i = 0; i < D.frame_refs.size(); ++i) {
      if (D.frame_refs[i].entity == f.entity && D.frame_refs[i].frame == f.frame) {
        return static_cast<int>(i);
      }
    }
    const Deployment::Entity& e = D.entities[f.entity];
    D.frame_refs.push_back(f);
    c.frames.push_back(e.name + "." + e.model.frame_names()[static_cast<std::size_t>(f.frame)]);
    return static_cast<int>(D.frame_refs.size()) - 1;
  };
  for (const Deployment::Task& t : D.tasks) {
    if (!t.feature) continue;
    frame(t.o1);
    frame(t.o2);
  }
  for (std::size_t ei = 0; ei < D.entities.size(); ++ei) {
    frame({static_cast<int>(ei), D.entities[ei].root_link});
  }
  // (comanip) The frames whose external wrench a controller yields to: o2 of those tasks.
  for (Deployment::Task& t : D.tasks) {
    if (!t.feature || t.cc_type == nullptr || !t.cc_type->takes_wrench) continue;
    const std::string& name = c.frames[static_cast<std::size_t>(frame(t.o2))];
    const auto it = std::find(c.wrench_frames.begin(), c.wrench_frames.end(), name);
    t.wrench = static_cast<int>(it - c.wrench_frames.begin());
    if (it == c.wrench_frames.end()) c.wrench_frames.push_back(name);
  }
  for (const Deployment::Task& t : D.tasks) {
    if (!t.feature) continue;
    for (FrameAt r : {t.o1, t.o2}) {
      if (!D.entities[r.entity].robot) continue;
      for (FrameAt o : {t.o1, t.o2}) {
        const Deployment::Entity& e = D.entities[o.entity];
        if (e.robot) continue;
        // The nearest joint that moves the object frame (prismatic: a drawer, the grasp pulls
        // it along its axis; revolute or continuous: a door, the grasp turns it about its axis).
        // (comanip) A carried object (a tray): the grasp moves all of it (joint -1).
        const int joint = e.carried ? -1 : e.model.frame_motion(o.frame);
        if (joint < 0 && !e.carried) continue;
        const GraspPair p{frame(r), frame(o), joint < 0 ? -1 : e.offset + joint};
        bool known = false;
        for (const GraspPair& q : c.grasp_pairs) {
          known = known || (q.tool_frame == p.tool_frame && q.object_frame == p.object_frame);
        }
        if (known) continue;
        c.grasp_pairs.push_back(p);
        D.held_joints.push_back({o.entity, joint});
      }
    }
  }
}

// Every task has its rows in every level: the problem must fit the dense solver.
bool Deployer::check_problem_size() {
  long long rows = 0;
  for (const Deployment::Task& t : D.tasks) rows += t.m;
  const auto levels = static_cast<long long>(D.priorities.size());
  if (rows * levels <= kMaxSolverRows) return true;
  diags.error("app.itasc.task_settings",
              std::to_string(D.tasks.size()) + " tasks with " + std::to_string(rows) + " rows in " +
                  std::to_string(levels) + (levels == 1 ? " priority level" : " priority levels") +
                  " make a solver problem of " + std::to_string(rows * levels) +
                  " rows, above the limit of " + std::to_string(kMaxSolverRows),
              m.itasc.origin.where,
              "every task has its rows in every level (a statechart can move it there): use "
              "fewer distinct priorities or fewer tasks");
  return false;
}

// The engine's own events and the driver's, by id.
void Deployer::intern_events() {
  for (Deployment::Task& t : D.tasks) t.converged_event = intern("e_" + t.name + "_converged");
  for (Deployment::Generator& g : D.generators) {
    g.finished_event = intern("e_" + g.name + "_finished");
  }
  D.emergency_event = intern("e_emergency");  // raised when a fault latches
  D.stalled_event = intern("e_stalled");
  for (Deployment::Task& t : D.tasks) t.stalled_event = intern("e_" + t.name + "_stalled");
  D.stall_time = options.stall_time;
  D.event_queue_capacity = 4 * (D.tasks.size() + D.generators.size()) + 64;
  if (D.driver_type) {
    for (const std::string& ev : D.driver_type->driver_events) (void)intern(ev);
  }
}

// Solver: one block per task in every level, active only in the task's current level, so
// statecharts can move tasks between levels without reallocating.
void Deployer::lay_out_problem() {
  D.layout = std::make_unique<solver::ProblemLayout>(D.n, static_cast<int>(D.priorities.size()));
  for (Deployment::Task& t : D.tasks) {
    for (std::size_t l = 0; l < D.priorities.size(); ++l) {
      const std::string name = t.name + "@" + std::to_string(D.priorities[l]);
      if (t.sparse) {
        t.blocks.push_back(static_cast<int>(D.layout->blocks().size()));
        for (int i = 0; i < t.m; ++i) {
          D.layout->add_block(name + "#" + std::to_string(i + 1), static_cast<int>(l), 1,
                              solver::RowKind::Equality);
        }
      } else {
        t.blocks.push_back(
            D.layout->add_block(name, static_cast<int>(l), t.m, solver::RowKind::Equality));
      }
    }
  }
  D.joint_scale.resize(D.n);
  for (int i = 0; i < D.n; ++i) D.joint_scale[i] = 1.0 / std::sqrt(joint_weight[i]);
  D.uses_bounds = static_cast<bool>(solver_type->joint_bounds);
  D.limits.q_min = Eigen::Map<const Eigen::VectorXd>(D.lower.data(), D.n);
  D.limits.q_max = Eigen::Map<const Eigen::VectorXd>(D.upper.data(), D.n);
  D.limits.qdot_max = Eigen::Map<const Eigen::VectorXd>(D.vmax.data(), D.n);
  if (D.uses_bounds) {
    const JointBoundOptions b = solver_type->joint_bounds(solver_cfg);
    D.limits.margin = b.margin;
    D.limits.gain = b.gain;
  }
}

}  // namespace

std::unique_ptr<Engine> Engine::deploy(const model::Model& m, const DeployOptions& options,
                                       Diagnostics& diags) {
  const Registry& reg = options.registry ? *options.registry : builtin_registry();
  auto dep = std::make_unique<Deployment>();
  Deployer d(m, reg, options, diags, *dep);
  dep->model = &m;

  if (!d.add_entities()) return nullptr;
  d.place_scene();
  d.choose_driver();
  d.add_priorities();
  for (std::size_t ti = 0; ti < m.tasks.size(); ++ti) d.add_task(ti);
  for (std::size_t gi = 0; gi < m.setpoint_generators.size(); ++gi) d.add_generator(gi);
  d.check_solver();
  // What a driver is given; the driver type's own checks against it.
  d.build_driver_context();
  if (dep->driver_type && dep->driver_type->check_driver) {
    dep->driver_type->check_driver(dep->driver_config, dep->context, diags);
  }
  if (d.new_errors() || !d.check_problem_size()) return nullptr;
  d.intern_events();
  d.lay_out_problem();

  // The Deployment is complete: from here on it is const, and the Data is sized for it.
  auto impl = std::make_unique<Impl>(std::move(dep), options);
  const Deployment& D = *impl->dep;
  Data& data = impl->data;
  for (std::size_t ti = 0; ti < D.tasks.size(); ++ti) {
    data.tasks[ti].cc = std::move(d.controllers[ti]);
  }
  for (std::size_t gi = 0; gi < D.generators.size(); ++gi) {
    data.generators[gi].g = std::move(d.generators[gi]);
  }
  data.stall.tasks.resize(D.tasks.size());
  for (StallWatch::Task& w : data.stall.tasks) w.by_joint.assign(static_cast<std::size_t>(D.n), 0);
  data.stall.joint_limit.assign(static_cast<std::size_t>(D.n), StallLimit::None);
  for (std::size_t ti = 0; ti < D.tasks.size(); ++ti) {
    const Deployment::Task& t = D.tasks[ti];
    for (std::size_t l = 0; l < D.priorities.size(); ++l) {
      activate(D, data, ti, static_cast<int>(l),
               static_cast<int>(l) == t.level && t.enabled && t.weight > 0.0);
    }
  }
  data.solver = d.solver_type->make_solver(d.solver_cfg, *D.layout);
  if (options.load_statecharts) {
    install_chart_api(D, data);
    load_charts(data, m, diags);
  }
  if (d.new_errors()) return nullptr;
  return std::unique_ptr<Engine>(new Engine(std::move(impl)));
}

}  // namespace itasc::runtime
