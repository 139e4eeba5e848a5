// itasc::MujocoDriver: setup (URDFs -> MJCF -> mjModel, initial state, servo gains), the
// allocation-free period (setpoints, substeps with gravity compensation, instability checks,
// velocity tracking) and the physical grasp (a weld closed at the pose the gripper holds).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "itasc/core/suggest.hpp"
#include "itasc/drivers/mujoco.hpp"
#include "scene_mjcf.hpp"

namespace itasc::drivers {

using runtime::Status;
using runtime::StatusCode;

namespace {

// MuJoCo prints its warnings (an unstable step) to stdout by default; the driver reads the
// warning counters instead and reports through Status.
void quiet_warning(const char*) {}

}  // namespace

std::vector<runtime::PropertySpec> mujoco_driver_properties() {
  using runtime::PropertySpec;
  using V = runtime::ValueType;
  return {
      PropertySpec("initial_positions", V::RealMap)
          .no_default()
          .described("initial joint positions by joint name"),
      PropertySpec("grasp_distance", V::Real)
          .default_to(0.01)
          .at_least(0.0)
          .described("e_grasp welds a gripper to a handle closer than this (m)"),
      PropertySpec("substeps", V::Count)
          .default_to(2)
          .at_least(1)
          .at_most(1000)
          .described("MuJoCo steps per control period (timestep = period / substeps)"),
      PropertySpec("servo_bandwidth", V::Real)
          .default_to(100.0)
          .at_least(1e-3)
          .described("velocity servo bandwidth (1/s): gain = bandwidth x the joint's inertia "
                     "at the initial configuration"),
      PropertySpec("velocity_gains", V::RealMap)
          .no_default()
          .described("velocity servo gain by joint name (N m s/rad or N s/m), instead of the "
                     "bandwidth's"),
      PropertySpec("force_limits", V::RealMap)
          .no_default()
          .described("servo force limit by joint name (N m or N), instead of the URDF effort"),
      PropertySpec("gravity", V::Boolean).default_to(1.0).described("gravity (-9.81 m/s^2 on z)"),
      PropertySpec("gravity_compensation", V::Boolean)
          .default_to(1.0)
          .described("robot joints carry their links' weight, outside the servo's force limit "
                     "(the PR2's spring counterbalance, most arms' controllers)"),
      PropertySpec("integrator", V::Text)
          .default_to("euler")
          .one_of({"euler", "implicit"})
          .described("MuJoCo integrator: semi-implicit Euler (4x faster), or implicit in "
                     "velocity for servos too stiff for Euler"),
      PropertySpec("contacts", V::Boolean)
          .default_to(0.0)
          .described("contact between the URDFs' collision geometries"),
  };
}

MujocoOptions MujocoOptions::from(const runtime::Config& c) {
  MujocoOptions o;
  o.robot = c.text("robot");
  if (c.given("period")) o.period = c.real("period");
  o.grasp_distance = c.real("grasp_distance");
  o.substeps = static_cast<int>(c.integer("substeps"));
  o.servo_bandwidth = c.real("servo_bandwidth");
  o.gravity = c.boolean("gravity");
  o.gravity_compensation = c.boolean("gravity_compensation");
  o.implicit = c.text("integrator") == "implicit";
  o.contacts = c.boolean("contacts");
  auto map = [&](std::string_view name, std::vector<JointValue>& out, SourceRegion& where) {
    if (const runtime::ConfigValue* v = c.find(name)) {
      for (std::size_t k = 0; k < v->texts.size() && k < v->reals.size(); ++k) {
        out.push_back({v->texts[k], v->reals[k]});
      }
      where = v->where;
    }
  };
  map("initial_positions", o.initial_positions, o.initial_positions_at);
  map("velocity_gains", o.velocity_gains, o.velocity_gains_at);
  map("force_limits", o.force_limits, o.force_limits_at);
  return o;
}

struct MujocoDriver::Impl {
  MujocoOptions opt;
  runtime::DriverContext ctx;
  std::vector<detail::EntityModel> entities;
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;

  // Robot joints (Engine::joint_names() order) and object joints (object_joint_names() order).
  std::vector<int> q_adr, v_adr, actuator;
  std::vector<int> obj_q_adr, obj_v_adr;
  // The servo of robot joint i: tau = kp (q_ref - q) + kv (u - qdot), q_ref integrating the
  // setpoint u (a PI velocity loop, as joint controllers have: no steady error under a load
  // such as gravity or a drawer's friction). Clamped to +-force_limit (0: unlimited).
  std::vector<double> kv, kp, force_limit, velocity_limit, q_ref, setpoint;
  std::size_t clamps = 0;
  // The robot joint whose servo is stiffest for its inertia at this timestep (explicit Euler is
  // stable for (kv dt + kp dt^2) / M_ii below about 2), and that number.
  int stiffest = -1;
  double stiffness = 0.0;
  bool compensating = false;  // gravity compensation on the robot joints
  int last_fastest = -1;      // the fastest joint after the last good step
  // Grasp pairs: weld, tool body, object body.
  std::vector<int> weld, tool_body, object_body;
  // Tracking: command vs measured velocity.
  std::vector<double> command, sumsq;
  std::vector<VelocityTracking> tracking;
  long long periods = 0;
  // Reasons for an unstable step, one per MuJoCo joint (built at setup: the period allocates
  // nothing, and Status holds a pointer to static-lifetime text).
  std::vector<std::string> unstable;
  std::string unstable_unknown =
      "MujocoDriver: the physics step became unstable (NaN or huge "
      "values); lower the servo gains or raise substeps";
  int warnings_seen = 0;
  bool failed = false;

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  int warnings() const noexcept {
    return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQVEL].number +
           d->warning[mjWARN_BADQPOS].number;
  }

  const char* unstable_reason(int joint) const noexcept {
    return joint >= 0 && joint < static_cast<int>(unstable.size()) ? unstable[joint].c_str()
                                                                   : unstable_unknown.c_str();
  }

  // qfrc_applied: minus the gravity torque on each robot joint, from the mass and centre of
  // mass of everything the joint carries (MuJoCo's subtree data, computed by mj_step1): for a
  // hinge axis . ((com - anchor) x m g), for a slide axis . m g. O(joints), no Jacobians.
  void compensate_gravity() noexcept {
    if (!compensating) return;
    const double* g = m->opt.gravity;
    for (std::size_t i = 0; i < v_adr.size(); ++i) {
      const int dof = v_adr[i], j = m->dof_jntid[dof], b = m->dof_bodyid[dof];
      const double mass = m->body_subtreemass[b];
      const double* axis = d->xaxis + 3 * j;
      const double f[3] = {mass * g[0], mass * g[1], mass * g[2]};
      double torque;
      if (m->jnt_type[j] == mjJNT_SLIDE) {
        torque = mju_dot3(axis, f);
      } else {
        double r[3], rxf[3];
        mju_sub3(r, d->subtree_com + 3 * b, d->xanchor + 3 * j);
        mju_cross(rxf, r, f);
        torque = mju_dot3(axis, rxf);
      }
      d->qfrc_applied[dof] = -torque;
    }
  }

  // Past any speed a servoed joint reaches: the step has gone unstable (MuJoCo itself only
  // notices at 1e10, after resetting the state).
  static constexpr double kRunaway = 1e3;  // rad/s or m/s

  // The joint moving fastest now, and whether that is a runaway.
  int fastest(bool& runaway) const noexcept {
    int best = 0;
    double v = -1.0;
    runaway = false;
    for (int k = 0; k < m->nv; ++k) {
      const double a = std::abs(d->qvel[k]);
      if (!std::isfinite(d->qvel[k])) {
        runaway = true;
        return m->dof_jntid[k];
      }
      if (a > v) {
        v = a;
        best = k;
      }
    }
    runaway = v > kRunaway;
    return m->nv > 0 ? m->dof_jntid[best] : -1;
  }

  bool build(runtime::Measured& first, Diagnostics& diags);
};

namespace {

// Finds `name` among the robot joints (by URDF name); -1 after a did-you-mean diagnostic.
int find_joint(const runtime::DriverContext& ctx, std::string_view entity, const std::string& name,
               std::string_view property, const SourceRegion& where, Diagnostics& diags) {
  std::vector<std::string> names;
  int index = -1;
  for (const runtime::SceneEntity& se : ctx.entities) {
    if (!se.robot || (!entity.empty() && se.name != entity)) continue;
    for (std::size_t i = 0; i < se.joints.size(); ++i) {
      names.push_back(se.joints[i].name);
      if (se.joints[i].name == name && index < 0) index = se.offset + static_cast<int>(i);
    }
  }
  if (index < 0) {
    diags.error(ctx.path + "." + std::string(property),
                "MujocoDriver: no moving joint '" + name + "' in " +
                    (entity.empty() ? std::string("the scene's robots") : std::string(entity)),
                where, did_you_mean(name, names));
  }
  return index;
}

const runtime::SceneJoint* scene_joint(const runtime::DriverContext& ctx, int at) {
  for (const runtime::SceneEntity& se : ctx.entities) {
    if (se.robot && at >= se.offset && at < se.offset + static_cast<int>(se.joints.size())) {
      return &se.joints[static_cast<std::size_t>(at - se.offset)];
    }
  }
  return nullptr;
}

// The properties' per-joint values, by robot joint index (NaN: not given).
struct Overrides {
  std::vector<double> initial, gain, force;
};

std::optional<Overrides> resolve(const MujocoOptions& opt, const runtime::DriverContext& ctx,
                                 Diagnostics& diags) {
  const std::size_t errors = diags.count(Severity::Error);
  const std::size_t n = ctx.joint_names.size();
  const double none = std::numeric_limits<double>::quiet_NaN();
  Overrides o{std::vector<double>(n, none), std::vector<double>(n, none),
              std::vector<double>(n, none)};
  // initial_positions name the driver's robot's joints (the first robot when it names none).
  std::string robot = ctx.robot >= 0 && ctx.robot < static_cast<int>(ctx.entities.size())
                          ? ctx.entities[static_cast<std::size_t>(ctx.robot)].name
                          : opt.robot;
  for (const runtime::SceneEntity& se : ctx.entities) {
    if (robot.empty() && se.robot) robot = se.name;
  }
  for (const JointValue& jv : opt.initial_positions) {
    const int at =
        find_joint(ctx, robot, jv.joint, "initial_positions", opt.initial_positions_at, diags);
    if (at < 0) continue;
    const runtime::SceneJoint* j = scene_joint(ctx, at);
    if (jv.value < j->lower || jv.value > j->upper) {
      diags.error(ctx.path + ".initial_positions",
                  "MujocoDriver: initial position " + std::to_string(jv.value) + " of joint '" +
                      jv.joint + "' is outside its limits [" + std::to_string(j->lower) + ", " +
                      std::to_string(j->upper) + "]",
                  opt.initial_positions_at);
      continue;
    }
    o.initial[static_cast<std::size_t>(at)] = jv.value;
  }
  for (const JointValue& jv : opt.velocity_gains) {
    const int at = find_joint(ctx, {}, jv.joint, "velocity_gains", opt.velocity_gains_at, diags);
    if (at >= 0) o.gain[static_cast<std::size_t>(at)] = jv.value;
  }
  for (const JointValue& jv : opt.force_limits) {
    const int at = find_joint(ctx, {}, jv.joint, "force_limits", opt.force_limits_at, diags);
    if (at >= 0) o.force[static_cast<std::size_t>(at)] = jv.value;
  }
  if (diags.count(Severity::Error) > errors) return std::nullopt;
  return o;
}

}  // namespace

bool check_mujoco_options(const MujocoOptions& options, const runtime::DriverContext& context,
                          Diagnostics& diags) {
  return resolve(options, context, diags).has_value();
}

void check_mujoco_driver(const runtime::Config& config, const runtime::DriverContext& context,
                         Diagnostics& diags) {
  (void)check_mujoco_options(MujocoOptions::from(config), context, diags);
}

bool MujocoDriver::Impl::build(runtime::Measured& first, Diagnostics& diags) {
  const std::size_t nq = ctx.joint_names.size(), no = ctx.object_joint_names.size();
  if (first.q.size() != nq || first.qdot.size() != nq || first.object_q.size() != no ||
      first.object_q_measured.size() != no) {
    diags.error(ctx.path, "MujocoDriver: the first measurement has " +
                              std::to_string(first.q.size()) + " joints and " +
                              std::to_string(first.object_q.size()) + " object joints, expected " +
                              std::to_string(nq) + " and " + std::to_string(no));
    return false;
  }
  // Kinematics of every entity (the checks `itasc check` makes on URDFs, and q0).
  const std::size_t errors_before = diags.count(Severity::Error);
  for (const runtime::SceneEntity& se : ctx.entities) {
    kinematics::UrdfOptions lo;
    lo.controlled = se.robot;
    std::optional<kinematics::KinematicModel> km = kinematics::load_urdf_file(se.urdf, diags, lo);
    if (!km) return false;
    for (const runtime::SceneJoint& j : se.joints) {
      if (!km->joint_index(j.name)) {
        diags.error(ctx.path, "MujocoDriver: entity '" + se.name + "' has no joint '" + j.name +
                                  "' in " + se.urdf);
      }
    }
    entities.push_back({se.urdf, std::move(*km)});
  }
  if (diags.count(Severity::Error) > errors_before) return false;

  const std::optional<Overrides> given = resolve(opt, ctx, diags);
  if (!given) return false;
  const std::optional<detail::SceneMjcf> doc = detail::write_scene_mjcf(ctx, opt, entities, diags);
  if (!doc) return false;
  xml = doc->xml;

  // Compile from memory: the document is a file in a MuJoCo virtual file system.
  {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    const char* file = "itasc_scene.xml";
    if (mj_makeEmptyFileVFS(&vfs, file, static_cast<int>(xml.size())) != 0) {
      diags.error(ctx.path, "MujocoDriver: MuJoCo's virtual file system refused the scene");
      return false;
    }
    std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, file)], xml.data(), xml.size());
    char error[1024] = "";
    m = mj_loadXML(file, &vfs, error, sizeof error);
    mj_deleteVFS(&vfs);
    if (!m) {
      detail::report_compile_error(error, ctx, entities, diags);
      return false;
    }
  }
  d = mj_makeData(m);
  mju_user_warning = quiet_warning;

  auto joint_id = [&](const runtime::SceneEntity& se, const std::string& j) {
    return mj_name2id(m, mjOBJ_JOINT, detail::mj_name(se.name, j).c_str());
  };
  q_adr.assign(nq, -1);
  v_adr.assign(nq, -1);
  actuator.assign(nq, -1);
  obj_q_adr.assign(no, -1);
  obj_v_adr.assign(no, -1);
  for (std::size_t k = 0; k < ctx.entities.size(); ++k) {
    const runtime::SceneEntity& se = ctx.entities[k];
    for (std::size_t i = 0; i < se.joints.size(); ++i) {
      const int j = joint_id(se, se.joints[i].name);
      const std::size_t at = static_cast<std::size_t>(se.offset) + i;
      if (j < 0 || at >= (se.robot ? nq : no)) {
        diags.error(ctx.path, "MujocoDriver: joint '" + se.joints[i].name + "' of entity '" +
                                  se.name + "' is not where the engine's joint order puts it");
        return false;
      }
      (se.robot ? q_adr : obj_q_adr)[at] = m->jnt_qposadr[j];
      (se.robot ? v_adr : obj_v_adr)[at] = m->jnt_dofadr[j];
      if (se.robot) {
        actuator[at] =
            mj_name2id(m, mjOBJ_ACTUATOR, detail::mj_name(se.name, se.joints[i].name).c_str());
      }
    }
  }
  unstable.assign(static_cast<std::size_t>(m->njnt), unstable_unknown);
  for (int j = 0; j < m->njnt; ++j) {
    const char* n = mj_id2name(m, mjOBJ_JOINT, j);
    if (!n) continue;
    const std::string full = n;
    const std::size_t slash = full.find('/');
    unstable[j] = "MujocoDriver: the physics step became unstable (NaN or huge values) at joint '" +
                  full.substr(slash + 1) + "' of entity '" + full.substr(0, slash) +
                  "'; lower its servo gain, or raise substeps";
  }
  compensating = opt.gravity && opt.gravity_compensation;
  for (std::size_t p = 0; p < ctx.grasp_pairs.size(); ++p) {
    weld.push_back(mj_name2id(m, mjOBJ_EQUALITY, doc->weld_names[p].c_str()));
    tool_body.push_back(m->eq_obj1id[weld.back()]);
    object_body.push_back(m->eq_obj2id[weld.back()]);
  }

  // Initial state: the model's initial positions, the driver's initial_positions on top.
  for (const runtime::SceneEntity& se : ctx.entities) {
    for (std::size_t i = 0; i < se.joints.size(); ++i) {
      d->qpos[(se.robot ? q_adr : obj_q_adr)[se.offset + i]] = se.joints[i].initial;
    }
  }
  for (std::size_t i = 0; i < nq; ++i) {
    if (!std::isnan(given->initial[i])) d->qpos[q_adr[i]] = given->initial[i];
  }
  if (diags.count(Severity::Error) > errors_before) return false;
  mj_forward(m, d);

  // Servos: gain from the bandwidth and the joint's inertia here, force limit from the effort.
  kv.assign(nq, 0.0);
  force_limit.assign(nq, 0.0);
  for (std::size_t k = 0; k < ctx.entities.size(); ++k) {
    const runtime::SceneEntity& se = ctx.entities[k];
    if (!se.robot) continue;
    for (std::size_t i = 0; i < se.joints.size(); ++i) {
      const std::size_t at = static_cast<std::size_t>(se.offset) + i;
      kv[at] = opt.servo_bandwidth * d->qM[m->dof_Madr[v_adr[at]]];  // M_ii, armature included
      force_limit[at] = se.joints[i].effort_limit;
    }
  }
  for (std::size_t i = 0; i < nq; ++i) {
    if (!std::isnan(given->gain[i])) kv[i] = given->gain[i];
    if (!std::isnan(given->force[i])) force_limit[i] = given->force[i];
  }
  // Critically damped position loop: kp = kv^2 / (4 M_ii), i.e. kv bandwidth / 4.
  kp.assign(nq, 0.0);
  velocity_limit.assign(nq, INFINITY);
  q_ref.assign(nq, 0.0);
  setpoint.assign(nq, 0.0);
  for (std::size_t i = 0; i < nq; ++i) {
    const int a = actuator[i];
    kp[i] = kv[i] * kv[i] / (4.0 * d->qM[m->dof_Madr[v_adr[i]]]);
    q_ref[i] = d->qpos[q_adr[i]];
    // force = ctrl - kp q - kv qdot, with ctrl = kp q_ref + kv u set each step.
    m->actuator_gainprm[a * mjNGAIN] = 1.0;
    m->actuator_biasprm[a * mjNBIAS + 1] = -kp[i];
    m->actuator_biasprm[a * mjNBIAS + 2] = -kv[i];
    m->actuator_forcelimited[a] = force_limit[i] > 0.0;
    m->actuator_forcerange[2 * a] = -force_limit[i];
    m->actuator_forcerange[2 * a + 1] = force_limit[i];
    m->actuator_ctrllimited[a] = 0;
    const double M = d->qM[m->dof_Madr[v_adr[i]]], h = m->opt.timestep;
    const double sigma = (kv[i] * h + kp[i] * h * h) / M;
    if (sigma > stiffness) {
      stiffness = sigma;
      stiffest = m->dof_jntid[v_adr[i]];
    }
    if (!opt.implicit && sigma > 2.0) {
      diags.warning(ctx.path + ".velocity_gains",
                    "MujocoDriver: the servo of joint '" + ctx.joint_names[i] +
                        "' is too stiff for its inertia at a timestep of " + std::to_string(h) +
                        " s ((kv dt + kp dt^2) / M = " + std::to_string(sigma) +
                        ", stable below 2): expect the step to become unstable",
                    opt.velocity_gains_at,
                    "lower its gain, raise substeps, or use integrator = \"implicit\"");
    }
    // The setpoint is clamped to the URDF velocity limit, as a joint controller does.
    const runtime::SceneJoint* j = scene_joint(ctx, static_cast<int>(i));
    if (j && std::isfinite(j->velocity_limit) && j->velocity_limit > 0.0) {
      velocity_limit[i] = j->velocity_limit;
    }
  }

  command.assign(nq, 0.0);
  sumsq.assign(nq, 0.0);
  tracking.assign(nq, {});
  warnings_seen = warnings();
  return true;
}

MujocoDriver::MujocoDriver(MujocoOptions options, const runtime::DriverContext& context)
    : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  impl_->ctx = context;
}

MujocoDriver::~MujocoDriver() = default;

bool MujocoDriver::open(runtime::Measured& first, Diagnostics& diags) {
  Impl& I = *impl_;
  if (I.m) {
    diags.error(I.ctx.path, "MujocoDriver: opened twice");
    return false;
  }
  if (!I.build(first, diags)) {
    I.failed = true;
    return false;
  }
  return read(first).ok();
}

Status MujocoDriver::read(runtime::Measured& out) noexcept {
  Impl& I = *impl_;
  if (!I.m || I.failed) return {StatusCode::NotConfigured, "MujocoDriver: not open"};
  if (out.q.size() != I.q_adr.size() || out.qdot.size() != I.q_adr.size() ||
      out.object_q.size() != I.obj_q_adr.size() ||
      out.object_q_measured.size() != I.obj_q_adr.size()) {
    return {StatusCode::WrongSize, "MujocoDriver: measurement sized for another scene"};
  }
  for (std::size_t i = 0; i < I.q_adr.size(); ++i) {
    out.q[i] = I.d->qpos[I.q_adr[i]];
    out.qdot[i] = I.d->qvel[I.v_adr[i]];
    if (!std::isfinite(out.q[i]) || !std::isfinite(out.qdot[i])) {
      return {StatusCode::NotFinite, I.unstable[I.m->dof_jntid[I.v_adr[i]]].c_str(),
              static_cast<int>(i)};
    }
  }
  for (std::size_t i = 0; i < I.obj_q_adr.size(); ++i) {
    out.object_q[i] = I.d->qpos[I.obj_q_adr[i]];
    out.object_q_measured[i] = 1;
  }
  for (std::size_t p = 0; p < out.grasped.size() && p < I.weld.size(); ++p) {
    out.grasped[p] = I.m->eq_active[I.weld[p]];
  }
  out.time = I.d->time;
  return {StatusCode::Ok};
}

Status MujocoDriver::write(const runtime::Command& cmd, const runtime::DriverView&) noexcept {
  Impl& I = *impl_;
  if (!I.m || I.failed) return {StatusCode::NotConfigured, "MujocoDriver: not open"};
  if (cmd.qdot.size() != I.actuator.size()) {
    return {StatusCode::WrongSize, "MujocoDriver: command sized for another scene"};
  }
  for (std::size_t i = 0; i < cmd.qdot.size(); ++i) {
    if (!std::isfinite(cmd.qdot[i])) {
      return {StatusCode::NotFinite, "MujocoDriver: command velocity not finite",
              static_cast<int>(i)};
    }
    I.command[i] = cmd.qdot[i];
    const double v = std::clamp(cmd.qdot[i], -I.velocity_limit[i], I.velocity_limit[i]);
    if (v != cmd.qdot[i]) ++I.clamps;
    I.setpoint[i] = v;
  }
  const double dt = I.m->opt.timestep;
  for (int s = 0; s < I.opt.substeps; ++s) {
    mj_step1(I.m, I.d);
    for (std::size_t i = 0; i < I.setpoint.size(); ++i) {
      // The reference integrates the setpoint; it stays within the force limit's reach of the
      // joint (anti-windup: a blocked joint does not wind up a jump for later).
      double& r = I.q_ref[i];
      r += I.setpoint[i] * dt;
      const double q = I.d->qpos[I.q_adr[i]];
      if (I.force_limit[i] > 0.0 && I.kp[i] > 0.0) {
        const double reach = I.force_limit[i] / I.kp[i];
        r = std::clamp(r, q - reach, q + reach);
      }
      I.d->ctrl[I.actuator[i]] = I.kp[i] * r + I.kv[i] * I.setpoint[i];
    }
    I.compensate_gravity();
    mj_step2(I.m, I.d);
    bool runaway = false;
    const int joint = I.fastest(runaway);
    if (runaway || I.warnings() != I.warnings_seen) {
      // Nothing after this is physics (MuJoCo resets the state after a bad step): stop here,
      // naming the joint that ran away (the fastest one before MuJoCo's reset).
      I.failed = true;
      // The culprit: the joint that ran away, else (MuJoCo reset the state) a servo too stiff
      // for Euler, else the fastest joint of the last good step.
      const int culprit = runaway ? joint : I.stiffness > 2.0 ? I.stiffest : I.last_fastest;
      return {StatusCode::DriverFailed, I.unstable_reason(culprit)};
    }
    I.last_fastest = joint;
  }
  ++I.periods;
  for (std::size_t i = 0; i < I.command.size(); ++i) {
    const double e = std::abs(I.d->qvel[I.v_adr[i]] - I.command[i]);
    I.sumsq[i] += e * e;
    I.tracking[i].max = std::max(I.tracking[i].max, e);
    I.tracking[i].rms = std::sqrt(I.sumsq[i] / static_cast<double>(I.periods));
  }
  return {StatusCode::Ok};
}

void MujocoDriver::on_event(std::string_view event, const runtime::DriverView&,
                            const runtime::EventSink& raise) {
  Impl& I = *impl_;
  if (!I.m || I.failed) return;
  if (event == "e_release") {
    for (int w : I.weld) I.m->eq_active[w] = 0;
    if (raise) raise("e_released");
    return;
  }
  if (event != "e_grasp") return;
  mj_kinematics(I.m, I.d);  // body poses of the state read() reported (the step's are older)
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < I.weld.size(); ++p) {
    const double dist = grasp_pair_distance(static_cast<int>(p));
    if (dist < best_d) {
      best_d = dist;
      best = static_cast<int>(p);
    }
  }
  if (best < 0 || !(best_d <= I.opt.grasp_distance)) {
    if (raise) raise("e_grasp_failed");
    return;
  }
  // Weld at the pose the gripper holds now (MuJoCo 2.2's weld data: anchor[3], then the pose of
  // body2 in body1's frame, pos[3] quat[4], then torquescale), so closing it moves nothing.
  const int b1 = I.tool_body[best], b2 = I.object_body[best];
  double* data = I.m->eq_data + mjNEQDATA * I.weld[best];
  mjtNum dp[3], q1inv[4];
  mju_sub3(dp, I.d->xpos + 3 * b2, I.d->xpos + 3 * b1);
  mju_negQuat(q1inv, I.d->xquat + 4 * b1);
  mju_rotVecQuat(data + 3, dp, q1inv);
  mju_mulQuat(data + 6, q1inv, I.d->xquat + 4 * b2);
  mju_zero3(data);
  data[10] = 1.0;
  for (int w : I.weld) I.m->eq_active[w] = 0;
  I.m->eq_active[I.weld[best]] = 1;
  if (raise) raise("e_grasped");
}

void MujocoDriver::close() noexcept {
  Impl& I = *impl_;
  if (!I.m) return;
  // Hold where the joints are, at rest.
  for (std::size_t i = 0; i < I.actuator.size(); ++i) {
    I.setpoint[i] = 0.0;
    I.q_ref[i] = I.d->qpos[I.q_adr[i]];
    I.d->ctrl[I.actuator[i]] = I.kp[i] * I.q_ref[i];
  }
}

double MujocoDriver::period() const noexcept { return impl_->opt.period; }
std::size_t MujocoDriver::limit_clamps() const noexcept { return impl_->clamps; }

bool MujocoDriver::grasping() const noexcept {
  const Impl& I = *impl_;
  if (!I.m) return false;
  for (int w : I.weld) {
    if (I.m->eq_active[w]) return true;
  }
  return false;
}

double MujocoDriver::grasp_pair_distance(int p) const noexcept {
  const Impl& I = *impl_;
  if (!I.m || p < 0 || p >= static_cast<int>(I.weld.size())) {
    return std::numeric_limits<double>::infinity();
  }
  mj_kinematics(I.m, I.d);  // the poses of the state read() reports (the step's are older)
  mjtNum dp[3];
  mju_sub3(dp, I.d->xpos + 3 * I.object_body[p], I.d->xpos + 3 * I.tool_body[p]);
  return mju_norm3(dp);
}

double MujocoDriver::simulated_time() const noexcept { return impl_->d ? impl_->d->time : 0.0; }
std::span<const VelocityTracking> MujocoDriver::tracking() const noexcept {
  return impl_->tracking;
}
std::span<const double> MujocoDriver::velocity_gains() const noexcept { return impl_->kv; }
std::span<const double> MujocoDriver::force_limits() const noexcept { return impl_->force_limit; }
const std::string& MujocoDriver::mjcf() const noexcept { return impl_->xml; }
const mjModel_* MujocoDriver::mujoco_model() const noexcept { return impl_->m; }
const mjData_* MujocoDriver::mujoco_data() const noexcept { return impl_->d; }

std::unique_ptr<runtime::Driver> make_mujoco_driver(const runtime::Config& config,
                                                    const runtime::DriverContext& context) {
  return std::make_unique<MujocoDriver>(MujocoOptions::from(config), context);
}

}  // namespace itasc::drivers
