// The engine's per-cycle work as free functions of (const Deployment&, Data&): kinematics, task
// outputs and rows, joint bounds, the command's limits, generators, monitors, and the events and
// statecharts they drive. Nothing here allocates after start() (tests/runtime: alloc tests).
#include "engine_impl.hpp"

namespace itasc::runtime {

// ---------------------------------------------------------------------------------------------
// Deployment lookups.

int Deployment::find_task(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (tasks[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Deployment::find_generator(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < generators.size(); ++i) {
    if (generators[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string> Deployment::task_names() const {
  std::vector<std::string> v;
  for (const Task& t : tasks) v.push_back(t.name);
  return v;
}

std::vector<std::string> Deployment::generator_names() const {
  std::vector<std::string> v;
  for (const Generator& g : generators) v.push_back(g.name);
  return v;
}

std::string Deployment::level_list() const {
  std::string levels;
  for (int x : priorities) levels += (levels.empty() ? "" : ", ") + std::to_string(x);
  return levels;
}

std::string unknown(std::string_view what, std::string_view name,
                    const std::vector<std::string>& known) {
  std::string msg = "unknown " + std::string(what) + " '" + std::string(name) + "'";
  const std::string help = did_you_mean(name, known);
  return help.empty() ? msg : msg + "; " + help;
}

// ---------------------------------------------------------------------------------------------
// Data.

Data::Data(const Deployment& dep, std::size_t event_log_capacity,
           std::size_t transition_log_capacity)
    : deployment(&dep), transitions(transition_log_capacity), events(event_log_capacity) {
  const auto n = static_cast<std::size_t>(dep.n);
  q.reserve(n);
  for (const Deployment::Entity& e : dep.entities) {
    if (!e.robot) continue;
    for (int i = 0; i < e.model.nq(); ++i) q.push_back(e.initial[i]);
  }
  qdot.assign(n, 0.0);
  qdot_prev = Eigen::VectorXd::Zero(dep.n);
  qdot_cmd = Eigen::VectorXd::Zero(dep.n);
  entities.reserve(dep.entities.size());
  for (const Deployment::Entity& de : dep.entities) {
    Entity e;
    e.kin = std::make_unique<kin::Data>(de.model);
    e.kin->world_T_root = de.world_T_root;
    e.q = de.initial;
    e.J.setZero(6, de.model.nq());
    entities.push_back(std::move(e));
  }
  tasks.reserve(dep.tasks.size());
  for (const Deployment::Task& dt : dep.tasks) {
    Task t;
    t.enabled = dt.enabled;
    t.weight = dt.weight;
    t.priority = dt.priority;
    t.level = dt.level;
    const auto m = static_cast<std::size_t>(dt.m);
    t.y.assign(m, 0.0);
    t.y_d.assign(m, 0.0);
    t.ydot_ff.assign(m, 0.0);
    t.ydot_d.assign(m, 0.0);
    t.error.assign(m, 0.0);
    t.w.assign(m, 1.0);
    t.ydot.assign(m, 0.0);
    if (dt.wrench >= 0) t.force.assign(m, 0.0);
    if (dt.feature) {
      t.J1.setZero(6, dep.n);
      t.J2.setZero(6, dep.n);
      t.Jq.setZero(6, dep.n);
      t.Jf.setZero(6, dt.m);
      t.H.setZero(dt.m, 6);
      t.A.setZero(dt.m, dep.n);
      t.chi = Eigen::VectorXd::Zero(dt.m);
    }
    tasks.push_back(std::move(t));
  }
  generators.resize(dep.generators.size());
  frame_poses.assign(dep.frame_refs.size(), Eigen::Isometry3d::Identity());
  object_q = dep.object_initial;
  wrenches.assign(dep.context.wrench_frames.size(), Wrench::Zero());
  holds.resize(dep.held_joints.size());
  external_seen.assign(dep.externals.size(), 0);
  problem = std::make_unique<solver::Problem>(*dep.layout);
  saturation.size(*dep.layout);
  for (int i = 0; i < dep.n; ++i) problem->joint_weight[i] = 1.0;
  event_names.assign(dep.event_names.begin(), dep.event_names.end());
  pending.reserve(dep.event_queue_capacity);
  call_numbers.reserve(kin::kMaxVkcDof + dep.joint_names.size() + 16);
  observer.data = this;
  sink = [this](std::string_view ev) { queue(intern(ev), true); };
}

Status belongs_to(const Deployment& dep, const Data& data) noexcept {
  if (data.deployment != &dep || data.tasks.size() != dep.tasks.size() ||
      data.generators.size() != dep.generators.size() ||
      data.entities.size() != dep.entities.size() ||
      data.q.size() != static_cast<std::size_t>(dep.n) || data.qdot_cmd.size() != dep.n ||
      data.holds.size() != dep.held_joints.size() ||
      data.frame_poses.size() != dep.frame_refs.size() ||
      data.object_q.size() != dep.object_initial.size() || data.problem == nullptr ||
      data.solver == nullptr) {
    return fail(StatusCode::InternalError, "the engine's data does not belong to its deployment");
  }
  return {};
}

int Data::intern(std::string_view e) {
  for (std::size_t i = 0; i < event_names.size(); ++i) {
    if (event_names[i] == e) return static_cast<int>(i);
  }
  event_names.emplace_back(e);
  return static_cast<int>(event_names.size()) - 1;
}

void Data::Observer::on_transition(const fsm::Chart& chart, fsm::TransitionId t) {
  for (ChartSlot& s : data->charts) {
    if (s.chart.get() == &chart) s.last_transition = t;
  }
}

void Data::Observer::on_enter(const fsm::Chart& chart, fsm::NodeId state) {
  const fsm::Node& n = chart.model().nodes[static_cast<std::size_t>(state)];
  if (!n.is_leaf()) return;
  for (ChartSlot& s : data->charts) {
    if (s.chart.get() != &chart) continue;
    const std::size_t t = static_cast<std::size_t>(s.last_transition);
    std::string_view where;  // a view of the slot's string (a ?: would copy it)
    if (s.last_transition >= 0 && t < s.transition_where.size()) where = s.transition_where[t];
    const TransitionRecord r{data->time, s.name, s.last_leaf, n.fqn, where};
    s.last_leaf = n.fqn;
    s.last_transition = -1;
    data->transitions.push(r);
    if (data->on_transition) data->on_transition(r);
    if (data->driver) data->driver->on_transition(r.chart, r.from, r.to);
  }
}

void Data::process_events() {
  if (dropped > 0) {
    runtime_diags.warning("", std::to_string(dropped) +
                                  " events raised in one cycle beyond the "
                                  "event queue's capacity were dropped at t=" +
                                  std::to_string(time) + " s");
    dropped = 0;
  }
  in_step = true;
  for (std::size_t k = 0; k < pending.size(); ++k) {
    const Pending p = pending[k];
    log_event(p.event);
    if (!p.from_driver) to_driver(p.event);  // may queue more (e_grasped)
    // "all" is always a target: the status can only be Delivered.
    if (!charts.empty()) (void)bus.raise(event_names[p.event], "all");
  }
  pending.clear();
  if (!charts.empty()) {
    // A failed action or an event limit: the charts' diagnostics, collected here, say which.
    (void)bus.run_all();
    collect_chart_diagnostics();
  }
  in_step = false;
  if (!pending.empty()) process_events();  // raised by actions through the engine
}

bool Data::finished() const noexcept {
  if (app_chart < 0) return false;
  const fsm::Chart& c = *charts[app_chart].chart;
  const fsm::NodeId leaf = c.active_leaf();
  if (leaf == fsm::kNoNode) return false;
  if (leaf == stopped_state || leaf == emergency_state) return true;
  // Else final: no transition leaves the active leaf or any of its ancestors below the root.
  for (fsm::NodeId n = leaf; n != fsm::kNoNode; n = c.model().nodes[n].parent) {
    if (c.model().nodes[n].parent == fsm::kNoNode) break;
    if (!c.model().nodes[n].out.empty()) return false;
  }
  return true;
}

bool Data::in_emergency() const noexcept {
  if (app_chart < 0 || emergency_state == fsm::kNoNode) return false;
  return charts[app_chart].chart->active_leaf() == emergency_state;
}

void Data::resolve_lifecycle() noexcept {
  if (app_chart < 0) return;
  const fsm::ChartModel& cm = charts[app_chart].chart->model();
  for (std::size_t i = 0; i < cm.nodes.size(); ++i) {
    if (cm.nodes[i].parent != 0) continue;
    if (cm.nodes[i].name == kLifecycleStopped) stopped_state = static_cast<fsm::NodeId>(i);
    if (cm.nodes[i].name == kLifecycleEmergency) emergency_state = static_cast<fsm::NodeId>(i);
  }
}

Status Data::outcome() const noexcept {
  if (!finished()) return {StatusCode::Working};
  if (in_emergency()) {
    return fail(StatusCode::Emergency, "the application entered its emergency state");
  }
  return {StatusCode::Finished};
}

// ---------------------------------------------------------------------------------------------
// Kinematics.

namespace {

const Eigen::Isometry3d& pose(const Data& data, Deployment::FrameAt f) noexcept {
  return kin::frame_pose(*data.entities[f.entity].kin, f.frame);
}

// The Jacobian of a frame over all robot joints (zero for objects), about its own origin.
Status frame_jacobian(const Deployment& dep, Data& data, Deployment::FrameAt f, Mat6X& J) noexcept {
  J.setZero();
  const Deployment::Entity& de = dep.entities[f.entity];
  if (!de.robot || de.model.nq() == 0) return {};
  Data::Entity& e = data.entities[f.entity];
  const kin::Result r = kin::frame_jacobian(de.model, *e.kin, f.frame, e.J);
  if (!r.ok()) return fail(StatusCode::KinematicsFailed, "the Jacobian of a task frame failed");
  J.middleCols(de.offset, de.model.nq()) = e.J;
  return {};
}

}  // namespace

Status evaluate_kinematics(const Deployment& dep, Data& data, const Measured* m) noexcept {
  // SceneElements the driver locates: where it measured them this period (else where they were).
  for (std::size_t k = 0; m != nullptr && k < dep.externals.size(); ++k) {
    if (!m->external_frames_valid[k]) continue;
    const Eigen::Isometry3d& T = m->external_frames[k];
    if (!T.matrix().allFinite()) {
      return fail(StatusCode::NotFinite, "Measured: an External scene location is not finite",
                  static_cast<int>(k));
    }
    const Deployment::ExternalAt& x = dep.externals[k];
    data.entities[static_cast<std::size_t>(x.entity)].kin->world_T_root = T * x.link_T_root;
    data.external_seen[k] = 1;
  }
  for (std::size_t ei = 0; ei < dep.entities.size(); ++ei) {
    const Deployment::Entity& de = dep.entities[ei];
    if (!de.robot) continue;
    Data::Entity& e = data.entities[ei];
    for (int i = 0; i < de.model.nq(); ++i) e.q[i] = data.q[de.offset + i];
    const kin::Result r = kin::forward_kinematics(de.model, *e.kin, e.q);
    if (!r.ok()) return fail(StatusCode::KinematicsFailed, "forward kinematics of a robot failed");
  }
  for (std::size_t k = 0; k < data.holds.size(); ++k) {
    Data::Hold& h = data.holds[k];
    const Deployment::HeldJoint& hj = dep.held_joints[k];
    const GraspPair& pair = dep.context.grasp_pairs[k];
    const bool held = m != nullptr ? m->grasped[k] != 0 : h.active;
    if (hj.qi < 0) {
      // (comanip) A carried object follows the tool rigidly, from where both were at the grasp
      // (the frames still hold the last evaluation); released, it stays where it was put.
      kin::Data& kd = *data.entities[hj.entity].kin;
      if (held && !h.active) {
        h.tool_T_root = data.frame_poses[pair.tool_frame].inverse() * kd.world_T_root;
      }
      h.active = held;
      if (held) kd.world_T_root = pose(data, dep.frame_refs[pair.tool_frame]) * h.tool_T_root;
      if (!kd.world_T_root.matrix().allFinite()) {
        return fail(StatusCode::NotFinite, "carried object's pose not finite", static_cast<int>(k));
      }
      continue;
    }
    if (held && !h.active) {
      // Grasped since the last period: from where the tool and the object were then (the
      // frames and the object's kinematics still hold the last evaluation).
      const kin::KinematicModel& model = dep.entities[hj.entity].model;
      const kin::Data& kd = *data.entities[hj.entity].kin;
      const Eigen::Vector3d axis = kd.joint_R[hj.qi] * model.q_joint(hj.qi).axis;
      const double norm = axis.norm();
      const Eigen::Vector3d& p0 = data.frame_poses[pair.tool_frame].translation();
      if (!(norm > 0.0) || !p0.allFinite()) {
        return fail(StatusCode::NotFinite, "grasp axis or point not valid", static_cast<int>(k));
      }
      h.axis = axis / norm;
      h.revolute = model.q_joint(hj.qi).type != kin::JointType::Prismatic;
      h.pivot = kd.joint_p[hj.qi];
      h.p0 = p0;
      h.q0 = data.object_q[pair.object_joint];
    }
    h.active = held;
    if (!h.active) continue;
    const Eigen::Vector3d p = pose(data, dep.frame_refs[pair.tool_frame]).translation();
    if (!p.allFinite()) return fail(StatusCode::NotFinite, "grasp point not finite");
    const int j = pair.object_joint;
    data.object_q[j] =
        h.revolute ? follow_grasp_revolute(h.q0, h.axis, h.pivot, h.p0, p, dep.object_lower[j],
                                           dep.object_upper[j])
                   : follow_grasp(h.q0, h.axis, h.p0, p, dep.object_lower[j], dep.object_upper[j]);
  }
  if (m != nullptr) {
    for (std::size_t j = 0; j < data.object_q.size(); ++j) {
      if (m->object_q_measured[j]) data.object_q[j] = m->object_q[j];
    }
  }
  for (std::size_t ei = 0; ei < dep.entities.size(); ++ei) {
    const Deployment::Entity& de = dep.entities[ei];
    if (de.robot) continue;
    Data::Entity& e = data.entities[ei];
    for (int i = 0; i < de.model.nq(); ++i) e.q[i] = data.object_q[de.offset + i];
    const kin::Result r = kin::forward_kinematics(de.model, *e.kin, e.q);
    if (!r.ok()) {
      return fail(StatusCode::KinematicsFailed, "forward kinematics of an object failed");
    }
  }
  for (std::size_t f = 0; f < dep.frame_refs.size(); ++f) {
    data.frame_poses[f] = pose(data, dep.frame_refs[f]);
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Tasks.

Status measure_task(const Deployment& dep, Data& data, std::size_t ti) noexcept {
  const Deployment::Task& dt = dep.tasks[ti];
  Data::Task& t = data.tasks[ti];
  if (dt.feature) {
    t.T = pose(data, dt.o1).inverse() * pose(data, dt.o2);
    const kin::VkcIkResult ik = dt.vkc->inverse(t.T, t.chi);
    if (ik.status == kin::VkcStatus::NotFinite || ik.status == kin::VkcStatus::WrongSize) {
      return fail(StatusCode::KinematicsFailed, "VKC inverse position kinematics failed");
    }
    for (int i = 0; i < dt.m; ++i) t.y[i] = t.chi[i];
    t.dist = t.T.translation().norm();
    t.angle = Eigen::AngleAxisd(t.T.linear()).angle();
  } else {
    const int offset = dep.entities[dt.robot].offset;
    for (int i = 0; i < dt.m; ++i) {
      t.y[i] = data.q[offset + i];
      t.ydot[i] = data.qdot[offset + i];
    }
  }
  return {};
}

Status task_rows(const Deployment& dep, Data& data, std::size_t ti) noexcept {
  const Deployment::Task& dt = dep.tasks[ti];
  Data::Task& t = data.tasks[ti];
  if (dt.feature) {
    const Eigen::Isometry3d& T1 = pose(data, dt.o1);
    const Eigen::Isometry3d& T2 = pose(data, dt.o2);
    // Ignored status: chi and Jf are sized at deploy (WrongSize cannot happen here).
    (void)dt.vkc->jacobian(t.chi, t.Jf);
    // J_f in world coordinates, about o2's origin (the reference point of the loop closure).
    const Eigen::Matrix3d R1 = T1.linear();
    t.Jf.topRows<3>() = R1 * t.Jf.topRows<3>();
    t.Jf.bottomRows<3>() = R1 * t.Jf.bottomRows<3>();
    // H: thresholded SVD pseudo-inverse of J_f.
    if (!solver::pseudo_inverse(t.Jf, dt.svd_threshold, t.H))
      return fail(StatusCode::Singular, "the SVD of a VKC's J_f did not converge");
    // J_q: the robots' twists of o2 relative to o1, both about o2's origin:
    // J(o1) qdot + J_f chidot = J(o2) qdot  =>  chidot = H (J(o2) - J(o1)) qdot.
    Status r = frame_jacobian(dep, data, dt.o1, t.J1);
    if (!r.ok()) return r;
    kin::change_reference_point(t.J1, T1.translation(), T2.translation());
    r = frame_jacobian(dep, data, dt.o2, t.J2);
    if (!r.ok()) return r;
    t.Jq = t.J2 - t.J1;
    t.A.noalias() = t.H * t.Jq;  // C_f = I, C_q = 0: A = C_q - C_f H J_q (J_q = J(o1) - J(o2))
    // (comanip) The wrench on o2 as forces on the feature coordinates: the power it puts into
    // the chain, w . (J_f chidot), is force . chidot.
    if (dt.wrench >= 0) {
      const Wrench& w = data.wrenches[static_cast<std::size_t>(dt.wrench)];
      for (int i = 0; i < dt.m; ++i) t.force[i] = t.Jf.col(i).dot(w);
    }
  }
  // Setpoints: the generator's, or "stay where you are" until one is started.
  const Data::Generator* g = dt.generator >= 0 ? &data.generators[dt.generator] : nullptr;
  if (g && g->started) {
    std::copy(g->g->position().begin(), g->g->position().end(), t.y_d.begin());
    std::copy(g->g->velocity().begin(), g->g->velocity().end(), t.ydot_ff.begin());
  } else if (!t.cc->has_own_setpoint()) {
    std::copy(t.y.begin(), t.y.end(), t.y_d.begin());
    std::fill(t.ydot_ff.begin(), t.ydot_ff.end(), 0.0);
  }
  const CcInput in{t.y, t.y_d, t.ydot_ff,
                   dt.feature ? std::span<const double>() : std::span<const double>(t.ydot),
                   t.force};
  const CcOutput out{t.ydot_d, t.error, t.w};
  const Status r = t.cc->compute(in, out);
  if (!r.ok()) return controller_fault(dep, data, ti, r);
  if (const Status c = check_controller(dep, data, ti); !c.ok()) return c;

  if (dt.feature) {
    // The pose the controller aims for, y + error: y_d for a controller of every coordinate, y
    // itself in the coordinates a partial one leaves free (error 0). (tracing, added)
    Eigen::Isometry3d Td;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kin::kMaxVkcDof, 1> aim(dt.m);
    for (int i = 0; i < dt.m; ++i) aim[i] = t.y[i] + t.error[i];
    (void)dt.vkc->forward(aim, Td);  // aim has the VKC's size
    t.pos_err = (Td.translation() - t.T.translation()).norm();
    t.rot_err = Eigen::AngleAxisd(Td.linear().transpose() * t.T.linear()).angle();
  } else {
    double worst = 0.0;
    for (double e : t.error) worst = std::max(worst, std::abs(e));
    t.pos_err = worst;
    t.rot_err = 0.0;
  }

  solver::Problem& problem = *data.problem;
  const Eigen::VectorXd& joint_scale = dep.joint_scale;
  if (dt.sparse) {
    // One block per row, active only while the row has weight: an empty level costs the
    // solver nothing (the joint-limit task is idle far from the limits).
    for (int i = 0; i < dt.m; ++i) {
      const int b = dt.blocks[t.level] + i;
      const double wi = t.w[i] * t.weight;
      problem.set_active(b, wi > 0.0);
      if (wi == 0.0) continue;
      problem.weight(b)[0] = wi;
      problem.ydot(b)[0] = t.ydot_d[i];
      auto A = problem.A(b);
      if (dt.feature) {
        A.row(0) = t.A.row(i).cwiseProduct(joint_scale.transpose());
      } else {
        A.row(0).setZero();
        const int col = dep.entities[dt.robot].offset + i;
        A(0, col) = joint_scale[col];
      }
    }
    return {};
  }
  const int b = dt.blocks[t.level];
  auto A = problem.A(b);
  auto ydot = problem.ydot(b);
  auto w = problem.weight(b);
  for (int i = 0; i < dt.m; ++i) {
    const double wi = t.w[i] * t.weight;
    w[i] = wi;
    ydot[i] = t.ydot_d[i];
    if (wi == 0.0) {
      // A weightless row would still take its null space in WDLS: drop it.
      A.row(i).setZero();
      ydot[i] = 0.0;
    } else if (dt.feature) {
      A.row(i) = t.A.row(i).cwiseProduct(joint_scale.transpose());
    } else {
      A.row(i).setZero();
      const int col = dep.entities[dt.robot].offset + i;
      A(i, col) = joint_scale[col];
    }
  }
  return {};
}

Status evaluate_tasks(const Deployment& dep, Data& data, bool enabled_only) noexcept {
  for (std::size_t ti = 0; ti < dep.tasks.size(); ++ti) {
    Status r = measure_task(dep, data, ti);
    if (r.ok() && (!enabled_only || data.tasks[ti].enabled)) r = task_rows(dep, data, ti);
    if (!r.ok()) return {r.code, r.reason, static_cast<int>(ti)};
  }
  return {};
}

void activate(const Deployment& dep, Data& data, std::size_t ti, int level, bool on) noexcept {
  const Deployment::Task& dt = dep.tasks[ti];
  const int nb = dt.sparse ? dt.m : 1;
  for (int k = 0; k < nb; ++k) data.problem->set_active(dt.blocks[level] + k, on);
}

void monitor(const Deployment& dep, Data& data, std::size_t ti) noexcept {
  const Deployment::Task& dt = dep.tasks[ti];
  Data::Task& t = data.tasks[ti];
  const Data::Generator* g = dt.generator >= 0 ? &data.generators[dt.generator] : nullptr;
  bool now = t.enabled && t.weight > 0.0 && (g == nullptr || (g->started && g->g->finished())) &&
             t.cc->settled();
  if (dt.feature) {
    now = now && t.pos_err <= dt.tolerance.position && t.rot_err <= dt.tolerance.orientation;
  } else {
    now = now && t.pos_err <= dt.tolerance.joint;
  }
  if (now && !t.converged) data.queue(dt.converged_event);
  t.converged = now;
}

// ---------------------------------------------------------------------------------------------
// Joint bounds and the command's limits.

Status set_bounds(const Deployment& dep, Data& data) noexcept {
  solver::Problem& problem = *data.problem;
  Eigen::Map<const Eigen::VectorXd> qv(data.q.data(), dep.n);
  const solver::Status s = solver::set_joint_bounds(problem, qv, dep.limits, dep.period);
  if (!s.ok()) return fail(StatusCode::SolverFailed, s.reason.data(), s.level);
  // Acceleration limits as bounds around the last command. Where they and the position
  // bounds leave nothing, the acceleration wins (the step after the solve enforces it anyway).
  for (int i = 0; i < dep.n; ++i) {
    const double reach = dep.amax[i] * dep.period;
    const double lo = data.qdot_prev[i] - reach, hi = data.qdot_prev[i] + reach;
    double& bmin = problem.qdot_min[i];
    double& bmax = problem.qdot_max[i];
    if (hi < bmin) {
      bmin = bmax = hi;
    } else if (lo > bmax) {
      bmin = bmax = lo;
    } else {
      bmin = std::max(bmin, lo);
      bmax = std::min(bmax, hi);
    }
  }
  problem.qdot_min.array() /= dep.joint_scale.array();
  problem.qdot_max.array() /= dep.joint_scale.array();
  return {};
}

// ---------------------------------------------------------------------------------------------
// Generators.

Status start_generator_at(const Deployment& dep, Data& data, std::size_t gi) noexcept {
  Data::Generator& g = data.generators[gi];
  Data::Task& t = data.tasks[static_cast<std::size_t>(dep.generators[gi].task)];
  const Status s = g.g->start(t.y);
  if (!s.ok()) return generator_fault(dep, data, gi, s);
  if (const Status c = check_generator(dep, data, gi); !c.ok()) return c;
  g.started = true;
  g.was_finished = false;
  t.converged = false;
  return {};
}

Status step_generators(const Deployment& dep, Data& data) noexcept {
  for (std::size_t gi = 0; gi < data.generators.size(); ++gi) {
    Data::Generator& g = data.generators[gi];
    if (!g.started) continue;
    const Status r = g.g->step(dep.period);
    if (!r.ok()) return generator_fault(dep, data, gi, r);
    if (const Status c = check_generator(dep, data, gi); !c.ok()) return c;
    if (g.g->finished() && !g.was_finished) data.queue(dep.generators[gi].finished_event);
    g.was_finished = g.g->finished();
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Run-time changes.

Outcome set_task_enabled(const Deployment& dep, Data& data, std::string_view task, bool on) {
  const int ti = dep.find_task(task);
  if (ti < 0) return Outcome::failure(unknown("task", task, dep.task_names()));
  Data::Task& t = data.tasks[ti];
  if (t.enabled != on) note_change(dep, data, ti);
  t.enabled = on;
  t.converged = false;
  activate(dep, data, ti, t.level, on && t.weight > 0.0);
  return Outcome::success();
}

Outcome set_task_weight(const Deployment& dep, Data& data, std::string_view task, double w) {
  const int ti = dep.find_task(task);
  if (ti < 0) return Outcome::failure(unknown("task", task, dep.task_names()));
  if (!(w >= 0.0) || !std::isfinite(w)) {
    return Outcome::failure("weight of task '" + std::string(task) +
                            "' must be a finite number >= 0");
  }
  Data::Task& t = data.tasks[ti];
  if (t.weight != w) note_change(dep, data, ti);
  t.weight = w;
  activate(dep, data, ti, t.level, t.enabled && w > 0.0);
  return Outcome::success();
}

Outcome set_task_priority(const Deployment& dep, Data& data, std::string_view task, int p) {
  const int ti = dep.find_task(task);
  if (ti < 0) return Outcome::failure(unknown("task", task, dep.task_names()));
  const auto it = std::find(dep.priorities.begin(), dep.priorities.end(), p);
  if (it == dep.priorities.end()) {
    return Outcome::failure("priority " + std::to_string(p) +
                            " is not a level of this model (levels: " + dep.level_list() + ")");
  }
  Data::Task& t = data.tasks[ti];
  if (t.priority != p) note_change(dep, data, ti);
  activate(dep, data, ti, t.level, false);
  t.level = static_cast<int>(it - dep.priorities.begin());
  t.priority = p;
  activate(dep, data, ti, t.level, t.enabled && t.weight > 0.0);
  return Outcome::success();
}

Outcome start_generator(const Deployment& dep, Data& data, std::string_view g) {
  const int gi = dep.find_generator(g);
  if (gi < 0) return Outcome::failure(unknown("setpoint generator", g, dep.generator_names()));
  const Status s = start_generator_at(dep, data, gi);
  if (!s.ok()) return Outcome::failure(s.reason, s.code);
  return Outcome::success();
}

Outcome stop_generator(const Deployment& dep, Data& data, std::string_view g) {
  const int gi = dep.find_generator(g);
  if (gi < 0) return Outcome::failure(unknown("setpoint generator", g, dep.generator_names()));
  data.generators[gi].g->stop();
  return Outcome::success();
}

Outcome set_generator_goal(const Deployment& dep, Data& data, std::string_view g,
                           std::span<const double> v) {
  const int gi = dep.find_generator(g);
  if (gi < 0) return Outcome::failure(unknown("setpoint generator", g, dep.generator_names()));
  const Status r = data.generators[gi].g->set_goal(v);
  if (!r.ok()) return Outcome::failure(r.reason, r.code);
  data.generators[gi].was_finished = false;
  data.tasks[dep.generators[gi].task].converged = false;
  return Outcome::success();
}

}  // namespace itasc::runtime
