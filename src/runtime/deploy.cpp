#include "engine_impl.hpp"

namespace itasc::runtime {

model::Catalog runtime_catalog() { return builtin_registry().catalog(); }

model::VerificationPass deployment_pass() {
  return {"deployment", [](const model::Model& m, Diagnostics& diags) {
            if (diags.has_errors()) return;
            DeployOptions o;
            o.load_statecharts = false;
            (void)Engine::deploy(m, o, diags);
          }};
}

// ---------------------------------------------------------------------------------------------
// Deployment.

namespace {

// Sizes the dense solver can hold (a model asking for more gets a diagnostic with the limit, not
// an allocation failure): its matrices grow with joints x rows, and every task has its rows in
// every priority level, so that a statechart can move it without reallocating.
constexpr int kMaxJoints = 1000;
constexpr long long kMaxSolverRows = 10000;

struct Deployer {
  const model::Model& m;
  const Registry& reg;
  Diagnostics& diags;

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
    diags.error(path, "no " + std::string(model::constructor_of(kind)) + " type '" +
                          std::string(name) + "' in the component registry",
                where, did_you_mean(name, reg.names(kind)));
    return nullptr;
  }
};

std::string entity_path(const model::Model& m, model::EntityKind k, std::size_t i) {
  (void)m;
  return k == model::EntityKind::Robot ? "app.itasc.robots[" + std::to_string(i + 1) + "]"
                                       : "app.itasc.objects[" + std::to_string(i + 1) + "]";
}

// Applies named joint positions; unknown names are diagnostics with a did-you-mean.
void apply_positions(const kin::Model& km, const ConfigValue& v, Eigen::VectorXd& q,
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

}  // namespace

// The scene as a driver sees it: entities, joints, the frames of every task and entity root, and
// the graspable pairs (a robot frame and an object frame of one task, the object frame moved by
// an object joint: a drawer's prismatic one or a door's revolute one).
void build_driver_context(Engine::Impl& E) {
  DriverContext& c = E.context;
  c.model = E.model;
  c.period = E.period;
  c.joint_names = E.joint_names;
  c.object_joint_names = E.object_joint_names;
  for (const Engine::Impl::Entity& e : E.entities) {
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
      j.initial = e.q[i];
      s.joints.push_back(std::move(j));
    }
    c.entities.push_back(std::move(s));
  }
  auto frame = [&](Engine::Impl::FrameAt f) {
    for (std::size_t i = 0; i < E.frame_refs.size(); ++i) {
      if (E.frame_refs[i].entity == f.entity && E.frame_refs[i].frame == f.frame) {
        return static_cast<int>(i);
      }
    }
    const Engine::Impl::Entity& e = E.entities[f.entity];
    E.frame_refs.push_back(f);
    c.frames.push_back(e.name + "." + e.model.frame_names()[static_cast<std::size_t>(f.frame)]);
    return static_cast<int>(E.frame_refs.size()) - 1;
  };
  for (const Engine::Impl::Task& t : E.tasks) {
    if (!t.feature) continue;
    frame(t.o1);
    frame(t.o2);
  }
  for (std::size_t ei = 0; ei < E.entities.size(); ++ei) {
    frame({static_cast<int>(ei), E.entities[ei].root_link});
  }
  for (const Engine::Impl::Task& t : E.tasks) {
    if (!t.feature) continue;
    for (Engine::Impl::FrameAt r : {t.o1, t.o2}) {
      if (!E.entities[r.entity].robot) continue;
      for (Engine::Impl::FrameAt o : {t.o1, t.o2}) {
        const Engine::Impl::Entity& e = E.entities[o.entity];
        if (e.robot) continue;
        // The nearest joint that moves the object frame (prismatic: a drawer, the grasp pulls
        // it along its axis; revolute or continuous: a door, the grasp turns it about its axis).
        const int joint = e.model.frame_motion(o.frame);
        if (joint < 0) continue;
        const GraspPair p{frame(r), frame(o), e.offset + joint};
        bool known = false;
        for (const GraspPair& q : c.grasp_pairs) {
          known = known || (q.tool_frame == p.tool_frame && q.object_frame == p.object_frame);
        }
        if (known) continue;
        c.grasp_pairs.push_back(p);
        Engine::Impl::Hold h;
        h.entity = o.entity;
        h.qi = joint;
        E.holds.push_back(h);
      }
    }
  }
  E.frame_poses.assign(E.frame_refs.size(), Eigen::Isometry3d::Identity());
}

std::unique_ptr<Engine> Engine::deploy(const model::Model& m, const DeployOptions& options,
                                       Diagnostics& diags) {
  const Registry& reg = options.registry ? *options.registry : builtin_registry();
  Deployer dep{m, reg, diags};
  auto impl = std::make_unique<Impl>();
  Impl& E = *impl;
  E.model = &m;
  E.events = RingLog<EventRecord>(options.event_log_capacity);
  E.transitions = RingLog<TransitionRecord>(options.transition_log_capacity);
  E.observer.impl = &E;
  const std::size_t errors_before = diags.count(Severity::Error);

  // Robots and objects.
  std::vector<Config> robot_cfg;
  std::vector<double> joint_weight;
  int n_obj = 0;
  auto add_entity = [&](const model::Component& c, const std::string& name, bool robot,
                        const std::string& path) {
    const ComponentType* t =
        dep.type(c.type, robot ? model::ComponentKind::Robot : model::ComponentKind::Object, path,
                 c.type_origin.where.known() ? c.type_origin.where : c.origin.where);
    std::vector<PropertySource> src = dep.sources(c, path);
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
        !c.shipped_urdf.empty() ? c.shipped_urdf : (t != nullptr ? t->urdf : std::string()),
        urdf_uri, m.base_dir);
    if (!urdf) {
      diags.error(path, "no URDF for " + name + ": type '" + c.type +
                            "' ships none and its config has no urdf property",
                  c.origin.where, "add a config entry {urdf = \"file://my_robot.urdf\"}");
      return;
    }
    const kin::Model* km = kin::cached_model(*urdf, diags, robot);
    if (!km) return;
    sizes.set("n_joints", km->nq());
    Config cfg =
        t ? check_config(t->properties, src, sizes, c.type, path, diags, c.origin.where) : Config{};
    Impl::Entity e;
    e.name = name;
    e.robot = robot;
    e.urdf = *urdf;
    e.model = *km;
    e.data = std::make_unique<kin::Data>(e.model);
    e.q = e.model.initial_configuration();
    e.J.setZero(6, e.model.nq());
    if (const ConfigValue* v = cfg.find("initial_configuration")) {
      apply_positions(e.model, *v, e.q, diags);
    }
    if (const ConfigValue* v = cfg.find("root_link")) {
      const auto f = e.model.frame_index(v->text);
      if (!f) {
        diags.error(v->model_path, "no link '" + v->text + "' in " + *urdf, v->where,
                    did_you_mean(v->text, e.model.frame_names()));
      } else if (e.model.frame_motion(*f) >= 0) {
        diags.error(v->model_path, "root_link '" + v->text + "' moves with joints of " +
                                       e.model.name() + "; it must be rigidly attached to the root",
                    v->where);
      } else {
        e.root_link = *f;
      }
    }
    if (robot) {
      e.offset = E.n;
      E.n += e.model.nq();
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
        E.joint_names.push_back(name + "." + q_names[i]);
        E.lower.push_back(e.model.lower_limits()[i]);
        E.upper.push_back(e.model.upper_limits()[i]);
        E.vmax.push_back(e.model.velocity_limits()[i] * (t ? scale : 1.0));
        E.amax.push_back(accel.size() == static_cast<std::size_t>(e.model.nq())
                             ? accel[static_cast<std::size_t>(i)]
                             : kDefaultAccelerationPerVelocity * E.vmax.back());
        joint_weight.push_back(jw[i]);
        E.q.push_back(e.q[i]);
      }
    } else {
      e.offset = n_obj;
      n_obj += e.model.nq();
      const std::vector<std::string> q_names = e.model.q_names();
      for (int i = 0; i < e.model.nq(); ++i) {
        E.object_joint_names.push_back(name + "." + q_names[i]);
      }
    }
    E.entities.push_back(std::move(e));
  };
  for (std::size_t i = 0; i < m.robots.size(); ++i) {
    add_entity(m.robots[i], m.robots[i].name, true, entity_path(m, model::EntityKind::Robot, i));
  }
  const std::size_t first_object = E.entities.size();
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    add_entity(m.objects[i], m.objects[i].name, false,
               entity_path(m, model::EntityKind::Object, i));
  }
  if (diags.count(Severity::Error) > errors_before) return nullptr;
  {
    const SourceRegion where = m.robots.empty() ? m.itasc.origin.where : m.robots[0].origin.where;
    const std::string path = m.robots.empty() ? "app.itasc.robots" : "app.itasc.robots[1]";
    if (E.n == 0) {
      diags.error(path, "no robot of the model has a moving joint: the solver has nothing to move",
                  where,
                  "a Robot's URDF needs revolute, continuous or prismatic joints; a thing that "
                  "does not move is an Object");
      return nullptr;
    }
    if (E.n > kMaxJoints) {
      diags.error(path,
                  "the robots have " + std::to_string(E.n) + " moving joints, above the limit of " +
                      std::to_string(kMaxJoints) +
                      " (the dense solver's matrices grow with their square)",
                  where);
      return nullptr;
    }
  }
  auto entity_of = [&](model::EntityKind k, std::size_t i) -> int {
    return static_cast<int>(k == model::EntityKind::Robot ? i : first_object + i);
  };

  // Scene placement.
  for (const model::ScenePlacement& s : m.scene) {
    Impl::Entity& e = E.entities[entity_of(s.entity.kind, s.entity.index)];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = s.rotation[3 * r + c];
      T.translation()[r] = s.position[r];
    }
    e.data->world_T_root = T;
    e.location = T;
    if (e.root_link > 0) {
      // The placed link is rigidly attached to the root: world_T_root = T * (root_T_link)^-1.
      kin::Data tmp(e.model);
      kin::forward_kinematics(e.model, tmp, e.q);
      e.data->world_T_root = T * kin::frame_pose(tmp, e.root_link).inverse();
    }
  }

  // Period and driver: the type the Driver entity names, its properties checked against that
  // type's entry. The first Driver entity is the one make_driver() builds.
  E.period = options.period > 0.0 ? options.period : 0.0;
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
    const ComponentType* t = dep.type(type_name, model::ComponentKind::Driver, path, type_where);
    if (!t) continue;
    Config cfg = check_config(t->properties, src, {}, type_name, path, diags, d.origin.where);
    if (cfg.given(kDriverRobotProperty) && cfg.text(kDriverRobotProperty) != d.robot.name) {
      diags.error(path + ".robot",
                  "driver file says robot '" + cfg.text(kDriverRobotProperty) +
                      "' but the model's Driver says '" + d.robot.name + "'",
                  cfg.find(kDriverRobotProperty)->where);
    }
    if (E.period == 0.0 && cfg.given(kDriverPeriodProperty)) {
      E.period = cfg.real(kDriverPeriodProperty);
    }
    if (!E.driver_type) {
      E.driver_type = t;
      E.driver_config = std::move(cfg);
      E.context.name = d.name;
      E.context.path = path;
      E.context.robot = static_cast<int>(d.robot.index);
    }
  }
  if (!E.driver_type && !options.fallback_driver.empty()) {
    E.driver_type = reg.find(options.fallback_driver);
    if (E.driver_type && E.driver_type->kind == model::ComponentKind::Driver) {
      E.driver_config = check_config(E.driver_type->properties, {}, {}, options.fallback_driver,
                                     "app.drivers", diags);
      E.context.name = "simulation";
      E.context.path = "app.drivers";
    } else {
      E.driver_type = nullptr;
    }
  }
  if (E.period == 0.0) E.period = 0.001;
  for (const Impl::Entity& e : E.entities) {
    if (e.robot) continue;
    for (int i = 0; i < e.model.nq(); ++i) {
      E.object_lower.push_back(e.model.lower_limits()[i]);
      E.object_upper.push_back(e.model.upper_limits()[i]);
      E.object_q.push_back(std::clamp(e.q[i], E.object_lower.back(), E.object_upper.back()));
    }
  }
  E.qdot.assign(E.n, 0.0);
  E.qdot_cmd = Eigen::VectorXd::Zero(E.n);

  // Priorities -> solver levels.
  for (const model::TaskSetting& s : m.task_settings) E.priorities.push_back(s.priority);
  std::sort(E.priorities.begin(), E.priorities.end());
  E.priorities.erase(std::unique(E.priorities.begin(), E.priorities.end()), E.priorities.end());
  if (E.priorities.empty()) E.priorities.push_back(1);

  // Tasks.
  for (std::size_t ti = 0; ti < m.tasks.size(); ++ti) {
    const model::Task& mt = m.tasks[ti];
    const model::TaskSetting& st = m.task_settings[mt.setting];
    const std::string path = "app.itasc.tasks[" + std::to_string(ti + 1) + "]";
    Impl::Task t;
    t.name = mt.name;
    t.path = path;
    t.weight = st.weight;
    t.priority = st.priority;
    t.level = static_cast<int>(
        std::lower_bound(E.priorities.begin(), E.priorities.end(), st.priority) -
        E.priorities.begin());
    t.cc_type = dep.type(mt.cc.type, model::ComponentKind::ConstraintController, path + ".cc",
                         mt.cc.type_origin.where.known() ? mt.cc.type_origin.where
                                                         : mt.cc.origin.where);
    if (!t.cc_type) continue;
    t.feature = t.cc_type->space == OutputSpace::Feature;
    if (t.feature) {
      if (!mt.vkc || !st.o1 || !st.o2) {
        diags.error(path, "task '" + mt.name + "' uses " + mt.cc.type +
                              ", which constrains feature coordinates: it needs a VKC and a "
                              "TaskSetting with o1 and o2",
                    mt.origin.where);
        continue;
      }
      const ComponentType* vt = dep.type(mt.vkc->type, model::ComponentKind::Vkc, path + ".vkc",
                                         mt.vkc->origin.where);
      std::vector<PropertySource> vsrc = dep.sources(*mt.vkc, path + ".vkc");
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
        diags.error(path + ".vkc", "task '" + mt.name + "' has no usable VKC chain (1 to " +
                                       std::to_string(kin::kMaxVkcDof) + " primitives)",
                    mt.vkc->origin.where);
        continue;
      }
      if (vcfg.find("svd_threshold")) t.svd_threshold = vcfg.real("svd_threshold");
      t.m = t.vkc->dof();
      auto frame_at = [&](const model::FrameRef& f) -> Impl::FrameAt {
        const int ei = entity_of(f.entity.kind, f.entity.index);
        const auto idx = E.entities[ei].model.frame_index(f.frame);
        if (!idx) {
          diags.error(f.entity.origin.path,
                      "failed to resolve frame " + f.entity.name + "." + f.frame,
                      f.entity.origin.where,
                      did_you_mean(f.frame, E.entities[ei].model.frame_names()));
          return {};
        }
        return {ei, *idx};
      };
      t.o1 = frame_at(*st.o1);
      t.o2 = frame_at(*st.o2);
      if (t.o1.entity < 0 || t.o2.entity < 0) continue;
      t.J1.setZero(6, E.n);
      t.J2.setZero(6, E.n);
      t.Jq.setZero(6, E.n);
      t.Jf.setZero(6, t.m);
      t.H.setZero(t.m, 6);
      t.A.setZero(t.m, E.n);
      t.chi = Eigen::VectorXd::Zero(t.m);
    } else {
      if (!st.robot) {
        diags.error(path, "task '" + mt.name + "' uses " + mt.cc.type +
                              ", which constrains the joints of a robot: its TaskSetting needs "
                              "robot = \"...\"",
                    st.origin.where);
        continue;
      }
      t.robot = static_cast<int>(st.robot->index);
      t.m = E.entities[t.robot].model.nq();
      if (t.m == 0) {
        diags.error(st.robot->origin.path,
                    "task '" + mt.name + "' constrains the joints of robot '" + st.robot->name +
                        "', which has no moving joints",
                    st.robot->origin.where);
        continue;
      }
    }
    SizeContext sizes;
    sizes.set("n_outputs", t.m);
    std::vector<PropertySource> src = dep.sources(mt.cc, path + ".cc");
    Config cfg = check_config(t.cc_type->properties, src, sizes, mt.cc.type, path + ".cc", diags,
                              mt.cc.origin.where);
    DeployContext ctx;
    ctx.name = mt.name;
    ctx.path = path + ".cc";
    ctx.outputs = t.m;
    if (!t.feature) {
      const Impl::Entity& e = E.entities[t.robot];
      for (int i = 0; i < t.m; ++i) {
        ctx.lower.push_back(E.lower[e.offset + i]);
        ctx.upper.push_back(E.upper[e.offset + i]);
        ctx.velocity.push_back(E.vmax[e.offset + i]);
      }
    }
    t.cc = t.cc_type->make_controller(cfg, ctx);
    t.sparse = t.cc->sparse_rows();
    if (t.cc_type->tolerance) t.tolerance = t.cc_type->tolerance(cfg);
    t.y.assign(t.m, 0.0);
    t.y_d.assign(t.m, 0.0);
    t.ydot_ff.assign(t.m, 0.0);
    t.ydot_d.assign(t.m, 0.0);
    t.error.assign(t.m, 0.0);
    t.w.assign(t.m, 1.0);
    t.ydot.assign(t.m, 0.0);
    E.tasks.push_back(std::move(t));
  }
  // Tasks with errors were left out; their generators are skipped below, the others still
  // checked, so that one run reports every property written wrong.

  // Setpoint generators.
  for (std::size_t gi = 0; gi < m.setpoint_generators.size(); ++gi) {
    const model::SetpointGenerator& mg = m.setpoint_generators[gi];
    const std::string path = "app.setpoint_generators[" + std::to_string(gi + 1) + "]";
    const ComponentType* t = dep.type(mg.type, model::ComponentKind::SetpointGenerator, path,
                                      mg.type_origin.where.known() ? mg.type_origin.where
                                                                   : mg.origin.where);
    const int ti = E.find_task(mg.task.name);
    if (!t || ti < 0) continue;
    Impl::Task& task = E.tasks[ti];
    SizeContext sizes;
    sizes.set("n_outputs", task.m);
    std::vector<PropertySource> src = dep.sources(mg, path);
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
      diags.error(path + ".task", "task '" + task.name + "' is already fed by setpoint generator '" +
                                      E.generators[task.generator].name + "'",
                  mg.task.origin.where);
      continue;
    }
    if (diags.count(Severity::Error) > errors_before) continue;
    DeployContext ctx;
    ctx.name = mg.name;
    ctx.path = path;
    ctx.outputs = task.m;
    Impl::Generator g;
    g.name = mg.name;
    g.g = t->make_generator(cfg, ctx);
    g.task = ti;
    task.generator = static_cast<int>(E.generators.size());
    E.generators.push_back(std::move(g));
  }
  // The solver's type and parameters (its config), checked with the rest; built below.
  const model::Solver& ms = m.solver;
  const ComponentType* solver_type =
      dep.type(ms.type, model::ComponentKind::Solver, "app.itasc.solver",
               ms.type_origin.where.known() ? ms.type_origin.where : ms.origin.where);
  Config solver_cfg;
  if (solver_type) {
    solver_cfg = check_config(solver_type->properties, dep.sources(ms, "app.itasc.solver"), {},
                              ms.type, "app.itasc.solver", diags, ms.origin.where);
  }
  // What a driver is given; the driver type's own checks against it.
  build_driver_context(E);
  if (E.driver_type && E.driver_type->check_driver) {
    E.driver_type->check_driver(E.driver_config, E.context, diags);
  }
  if (diags.count(Severity::Error) > errors_before) return nullptr;
  {
    long long rows = 0;
    for (const Impl::Task& t : E.tasks) rows += t.m;
    const auto levels = static_cast<long long>(E.priorities.size());
    if (rows * levels > kMaxSolverRows) {
      diags.error("app.itasc.task_settings",
                  std::to_string(E.tasks.size()) + " tasks with " + std::to_string(rows) +
                      " rows in " + std::to_string(levels) +
                      (levels == 1 ? " priority level" : " priority levels") +
                      " make a solver problem of " + std::to_string(rows * levels) +
                      " rows, above the limit of " + std::to_string(kMaxSolverRows),
                  m.itasc.origin.where,
                  "every task has its rows in every level (a statechart can move it there): use "
                  "fewer distinct priorities or fewer tasks");
      return nullptr;
    }
  }

  // Events.
  for (Impl::Task& t : E.tasks) t.converged_event = E.intern("e_" + t.name + "_converged");
  for (Impl::Generator& g : E.generators) g.finished_event = E.intern("e_" + g.name + "_finished");
  E.pending.reserve(4 * (E.tasks.size() + E.generators.size()) + 64);
  if (E.driver_type) {
    for (const std::string& ev : E.driver_type->driver_events) (void)E.intern(ev);
  }
  E.call_numbers.reserve(kin::kMaxVkcDof + E.joint_names.size() + 16);

  // Solver: one block per task in every level, active only in the task's current level, so
  // statecharts can move tasks between levels without reallocating.
  E.layout = std::make_unique<solver::ProblemLayout>(E.n, static_cast<int>(E.priorities.size()));
  for (Impl::Task& t : E.tasks) {
    for (std::size_t l = 0; l < E.priorities.size(); ++l) {
      const std::string name = t.name + "@" + std::to_string(E.priorities[l]);
      if (t.sparse) {
        t.blocks.push_back(static_cast<int>(E.layout->blocks().size()));
        for (int i = 0; i < t.m; ++i) {
          E.layout->add_block(name + "#" + std::to_string(i + 1), static_cast<int>(l), 1,
                              solver::RowKind::Equality);
        }
      } else {
        t.blocks.push_back(
            E.layout->add_block(name, static_cast<int>(l), t.m, solver::RowKind::Equality));
      }
    }
  }
  E.problem = std::make_unique<solver::Problem>(*E.layout);
  for (Impl::Task& t : E.tasks) {
    for (std::size_t l = 0; l < E.priorities.size(); ++l) {
      E.activate(t, static_cast<int>(l),
                 static_cast<int>(l) == t.level && t.enabled && t.weight > 0.0);
    }
  }
  E.joint_scale.resize(E.n);
  E.qdot_prev = Eigen::VectorXd::Zero(E.n);
  for (int i = 0; i < E.n; ++i) {
    E.problem->joint_weight[i] = 1.0;
    E.joint_scale[i] = 1.0 / std::sqrt(joint_weight[i]);
  }
  E.solver = solver_type->make_solver(solver_cfg, *E.layout);
  E.uses_bounds = static_cast<bool>(solver_type->joint_bounds);
  E.limits.q_min = Eigen::Map<const Eigen::VectorXd>(E.lower.data(), E.n);
  E.limits.q_max = Eigen::Map<const Eigen::VectorXd>(E.upper.data(), E.n);
  E.limits.qdot_max = Eigen::Map<const Eigen::VectorXd>(E.vmax.data(), E.n);
  if (E.uses_bounds) {
    const JointBoundOptions b = solver_type->joint_bounds(solver_cfg);
    E.limits.margin = b.margin;
    E.limits.gain = b.gain;
  }
  // Statecharts.
  if (options.load_statecharts) {
    install_chart_api(E);
    load_charts(E, m, diags);
  }
  if (diags.count(Severity::Error) > errors_before) return nullptr;
  return std::unique_ptr<Engine>(new Engine(std::move(impl)));
}

std::unique_ptr<Driver> make_driver(const Engine& engine, Diagnostics& diags) {
  const Engine::Impl& E = engine.impl();
  if (!E.driver_type) {
    diags.error("app.drivers", "the model has no Driver entity and no fallback driver is set", {},
                "add a Driver{...} to the application, or set DeployOptions::fallback_driver");
    return nullptr;
  }
  if (!E.driver_type->make_driver) {
    diags.error(E.context.path,
                "driver type '" + E.driver_type->name + "' has no factory in the registry");
    return nullptr;
  }
  try {
    std::unique_ptr<Driver> d = E.driver_type->make_driver(E.driver_config, E.context);
    if (!d) diags.error(E.context.path, "driver type '" + E.driver_type->name + "' made no driver");
    return d;
  } catch (const std::exception& ex) {
    diags.error(E.context.path,
                "driver type '" + E.driver_type->name + "' failed to start: " + ex.what());
    return nullptr;
  }
}

}  // namespace itasc::runtime
