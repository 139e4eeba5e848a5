// The engine's private state (not installed): shared by the files the engine is split into.
//   engine.cpp            the cycle (start/update), run-time changes, events, introspection
//   deploy.cpp            deploy(): the deployment steps as named functions
//   chart_api.cpp         the statecharts' itasc.* functions, one table
//   inline_properties.cpp inline config tables as property sources
//   task_math.cpp         per-cycle task arithmetic as free functions (task_math.hpp)
// Impl::dep is the deployment, fixed once deploy() returns; the rest is per-cycle data.
#pragma once

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <deque>

#include "itasc/core/source.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/dsl/loader.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"
#include "itasc/kinematics/urdf_files.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/task_math.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::runtime {

namespace kin = itasc::kinematics;

// The application lifecycle's end states (paper fig. 3) by the names the statechart library's
// lifecycle gives them.
inline constexpr std::string_view kLifecycleStopped = "stopped";
inline constexpr std::string_view kLifecycleEmergency = "emergency";
// Default acceleration limit per unit velocity limit (1/s): full speed in 0.1 s.
inline constexpr double kDefaultAccelerationPerVelocity = 10.0;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat6F = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kin::kMaxVkcDof>;
using MatF6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kin::kMaxVkcDof, 6>;

struct Engine::Impl {
  struct Entity {
    std::string name;
    bool robot = true;
    kin::Model model;
    std::unique_ptr<kin::Data> data;
    int offset = 0;  // robots: into q; objects: into the simulation's object joints
    int root_link = 0;  // the link the scene places (0: the URDF root)
    std::string urdf;   // resolved path
    Eigen::Isometry3d location = Eigen::Isometry3d::Identity();  // world <- root_link
    Eigen::VectorXd q;
    Mat6X J;  // 6 x model.nq() scratch
  };
  struct FrameAt {
    int entity = -1;
    int frame = -1;
  };
  struct Task {
    std::string name, path;
    const ComponentType* cc_type = nullptr;
    bool feature = true;
    bool sparse = false;  // rows switch on and off one by one (per-row blocks)
    bool enabled = true;
    double weight = 1.0;
    int priority = 1;
    int level = 0;
    FrameAt o1, o2;
    int robot = -1;  // entity index of a joint-space task's robot
    std::optional<kin::Vkc> vkc;
    double svd_threshold = 1e-6;
    std::unique_ptr<ConstraintController> cc;
    int generator = -1;
    int m = 0;
    std::vector<double> y, y_d, ydot_ff, ydot_d, error, w, ydot;
    Eigen::VectorXd chi;  // m entries (feature tasks)
    Mat6X J1, J2, Jq;     // 6 x n (feature tasks)
    Mat6F Jf;
    MatF6 H;
    Eigen::MatrixXd A;  // m x n
    std::vector<int> blocks;  // per level
    ConvergenceTolerance tolerance;
    double pos_err = 0, rot_err = 0, dist = 0, angle = 0;
    bool converged = false;
    int converged_event = -1;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  };
  struct Generator {
    std::string name;
    std::unique_ptr<SetpointGenerator> g;
    int task = -1;
    bool started = false;
    bool was_finished = false;
    int finished_event = -1;
  };

  // Charts.
  struct ChartSlot {
    std::string name;
    std::unique_ptr<fsm::Chart> chart;
    std::string_view last_leaf;  // a node's name in the chart's model
    // "file:line" of each transition, made at deploy so that a log record can view it.
    std::vector<std::string> transition_where;
    fsm::TransitionId last_transition = -1;  // the one taken last (it entered the next leaf)
  };
  struct Observer final : fsm::ChartObserver {
    Impl* impl = nullptr;
    void on_transition(const fsm::Chart& chart, fsm::TransitionId t) override {
      for (ChartSlot& s : impl->charts) {
        if (s.chart.get() == &chart) s.last_transition = t;
      }
    }
    void on_enter(const fsm::Chart& chart, fsm::NodeId state) override {
      const fsm::Node& n = chart.model().nodes[static_cast<std::size_t>(state)];
      if (!n.is_leaf()) return;
      for (ChartSlot& s : impl->charts) {
        if (s.chart.get() != &chart) continue;
        const std::size_t t = static_cast<std::size_t>(s.last_transition);
        std::string_view where;  // a view of the slot's string (a ?: would copy it)
        if (s.last_transition >= 0 && t < s.transition_where.size()) where = s.transition_where[t];
        const TransitionRecord r{impl->time, s.name, s.last_leaf, n.fqn, where};
        s.last_leaf = n.fqn;
        s.last_transition = -1;
        impl->transitions.push(r);
        if (impl->on_transition) impl->on_transition(r);
        if (impl->driver) impl->driver->on_transition(r.chart, r.from, r.to);
      }
    }
  };

  const model::Model* model = nullptr;
  double period = 0.001;
  double time = 0.0;
  std::vector<Entity> entities;
  int n = 0;  // robot joints, stacked
  std::vector<std::string> joint_names, object_joint_names;
  std::vector<double> q, qdot, lower, upper, vmax;  // vmax: scaled velocity limits
  // Acceleration limits: the commanded qdot changes by at most amax * period per cycle, from
  // qdot_prev (the last command; after start, the measured velocity).
  std::vector<double> amax;
  Eigen::VectorXd qdot_prev;
  Eigen::VectorXd qdot_cmd;
  // Joint weights as a change of variables z = Lq qdot, Lq = diag(sqrt(w)): the solver sees
  // A Lq^-1 with unit weights, so the hierarchy stays exact whatever the weights (the WDLS
  // formula with weights inside lets lower levels leak into higher ones).
  Eigen::VectorXd joint_scale;  // 1/sqrt(w)
  std::vector<Task> tasks;
  std::vector<Generator> generators;
  std::vector<int> priorities;  // level -> priority number
  std::unique_ptr<solver::ProblemLayout> layout;
  std::unique_ptr<solver::Problem> problem;
  std::unique_ptr<solver::Solver> solver;
  solver::JointLimits limits;
  bool uses_bounds = false;
  // The robot boundary: what a driver is given, the frames it sees, the objects' joints.
  DriverContext context;
  Driver* driver = nullptr;
  const ComponentType* driver_type = nullptr;  // of the model's (first) Driver entity
  Config driver_config;
  std::vector<FrameAt> frame_refs;             // context.frames
  std::vector<Eigen::Isometry3d> frame_poses;  // their world poses at the last evaluation
  std::vector<double> object_q, object_lower, object_upper;
  // The engine's estimate of an object joint the driver does not measure while a grasp pair
  // holds it: it follows the tool frame along the joint's axis, or about it for a revolute
  // joint (a door), with the axis and pivot as they were at the grasp (context.grasp_pairs order).
  struct Hold {
    int entity = -1, qi = -1;  // the object entity and its joint
    bool active = false;
    bool revolute = false;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    double q0 = 0.0;
  };
  std::vector<Hold> holds;
  EventSink sink;  // the driver's events into the queue
  bool started = false;

  // Interned event names: a deque, so that log records may view them while names are added.
  std::deque<std::string> event_names;
  std::vector<double> call_numbers;  // scratch of the statechart API (reserved)
  struct Pending {
    int event = -1;
    bool from_driver = false;  // not sent back to the driver
  };
  std::vector<Pending> pending;  // events raised this cycle (capacity reserved)

  std::unique_ptr<fsm::FsmHost> host;
  fsm::EventBus bus;
  std::vector<ChartSlot> charts;
  Observer observer;
  int app_chart = -1;
  RingLog<TransitionRecord> transitions;
  RingLog<EventRecord> events;
  // The lifecycle's end states of the application chart (paper fig. 3), resolved once.
  fsm::NodeId stopped_state = fsm::kNoNode, emergency_state = fsm::kNoNode;
  std::function<void(const TransitionRecord&)> on_transition;
  Diagnostics runtime_diags;
  bool in_step = false;

  Outcome set_enabled(std::string_view task, bool on);
  Outcome set_weight(std::string_view task, double w);
  Outcome set_priority(std::string_view task, int p);
  std::string level_list() const {
    std::string levels;
    for (int x : priorities) levels += (levels.empty() ? "" : ", ") + std::to_string(x);
    return levels;
  }
  Outcome start_gen(std::string_view g);
  Outcome stop_gen(std::string_view g);
  Outcome goal(std::string_view g, std::span<const double> v);

  int intern(std::string_view e) {
    for (std::size_t i = 0; i < event_names.size(); ++i) {
      if (event_names[i] == e) return static_cast<int>(i);
    }
    event_names.emplace_back(e);
    return static_cast<int>(event_names.size()) - 1;
  }
  std::size_t dropped = 0;  // events beyond the queue's capacity (reported, never silent)
  void queue(int ev, bool from_driver = false) noexcept {
    if (ev < 0) return;
    if (pending.size() < pending.capacity()) {
      pending.push_back({ev, from_driver});
    } else {
      ++dropped;
    }
  }
  void log_event(int ev) noexcept { events.push({time, event_names[ev]}); }
  DriverView view() const noexcept {
    DriverView v;
    v.frames = frame_poses;
    v.q = q;
    v.object_q = object_q;
    v.time = time;
    return v;
  }
  // An event for the connected driver (statechart actions, the engine's own events).
  void to_driver(int ev) {
    if (driver) driver->on_event(event_names[ev], view(), sink);
  }

  int find_task(std::string_view name) const {
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (tasks[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  int find_generator(std::string_view name) const {
    for (std::size_t i = 0; i < generators.size(); ++i) {
      if (generators[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  std::string unknown(std::string_view what, std::string_view name,
                      const std::vector<std::string>& known) const {
    std::string msg = "unknown " + std::string(what) + " '" + std::string(name) + "'";
    const std::string help = did_you_mean(name, known);
    return help.empty() ? msg : msg + "; " + help;
  }
  std::vector<std::string> task_names() const {
    std::vector<std::string> v;
    for (const Task& t : tasks) v.push_back(t.name);
    return v;
  }
  std::vector<std::string> generator_names() const {
    std::vector<std::string> v;
    for (const Generator& g : generators) v.push_back(g.name);
    return v;
  }

  const Eigen::Isometry3d& pose(FrameAt f) const {
    return kin::frame_pose(*entities[f.entity].data, f.frame);
  }

  // The Jacobian of a frame over all robot joints (zero for objects), about its own origin.
  void frame_jacobian(FrameAt f, Mat6X& J) noexcept {
    J.setZero();
    Entity& e = entities[f.entity];
    if (!e.robot || e.model.nq() == 0) return;
    kin::frame_jacobian(e.model, *e.data, f.frame, e.J);
    J.middleCols(e.offset, e.model.nq()) = e.J;
  }

  Status start_generator_at(int gi) noexcept {
    Generator& g = generators[gi];
    Task& t = tasks[g.task];
    const Status s = g.g->start(t.y);
    if (!s.ok()) return s;
    g.started = true;
    g.was_finished = false;
    t.converged = false;
    return {};
  }

  // Forward kinematics of the scene at q; the objects at their measured positions where the
  // driver measures them, else at the engine's estimate (a held object follows the tool).
  Status kinematics(const Measured* m) noexcept {
    for (Entity& e : entities) {
      if (!e.robot) continue;
      for (int i = 0; i < e.model.nq(); ++i) e.q[i] = q[e.offset + i];
      const kin::Result r = kin::forward_kinematics(e.model, *e.data, e.q);
      if (!r.ok())
        return fail(StatusCode::KinematicsFailed, "forward kinematics of a robot failed");
    }
    for (std::size_t k = 0; k < holds.size(); ++k) {
      Hold& h = holds[k];
      const GraspPair& pair = context.grasp_pairs[k];
      const bool held = m != nullptr ? m->grasped[k] != 0 : h.active;
      if (held && !h.active) {
        // Grasped since the last period: from where the tool and the object were then (the
        // frames and the object's kinematics still hold the last evaluation).
        const Entity& e = entities[h.entity];
        const Eigen::Vector3d axis = e.data->joint_R[h.qi] * e.model.q_joint(h.qi).axis;
        const double norm = axis.norm();
        const Eigen::Vector3d& p0 = frame_poses[pair.tool_frame].translation();
        if (!(norm > 0.0) || !p0.allFinite()) {
          return fail(StatusCode::NotFinite, "grasp axis or point not valid", static_cast<int>(k));
        }
        h.axis = axis / norm;
        h.revolute = e.model.q_joint(h.qi).type != kin::JointType::Prismatic;
        h.pivot = e.data->joint_p[h.qi];
        h.p0 = p0;
        h.q0 = object_q[pair.object_joint];
      }
      h.active = held;
      if (!h.active) continue;
      const Eigen::Vector3d p = pose(frame_refs[pair.tool_frame]).translation();
      if (!p.allFinite()) return fail(StatusCode::NotFinite, "grasp point not finite");
      const int j = pair.object_joint;
      object_q[j] = h.revolute ? follow_grasp_revolute(h.q0, h.axis, h.pivot, h.p0, p,
                                                       object_lower[j], object_upper[j])
                               : follow_grasp(h.q0, h.axis, h.p0, p, object_lower[j],
                                              object_upper[j]);
    }
    if (m != nullptr) {
      for (std::size_t j = 0; j < object_q.size(); ++j) {
        if (m->object_q_measured[j]) object_q[j] = m->object_q[j];
      }
    }
    for (Entity& e : entities) {
      if (e.robot) continue;
      for (int i = 0; i < e.model.nq(); ++i) e.q[i] = object_q[e.offset + i];
      const kin::Result r = kin::forward_kinematics(e.model, *e.data, e.q);
      if (!r.ok()) {
        return fail(StatusCode::KinematicsFailed, "forward kinematics of an object failed");
      }
    }
    for (std::size_t f = 0; f < frame_refs.size(); ++f) frame_poses[f] = pose(frame_refs[f]);
    return {};
  }

  // The task's outputs: chi_f by inverse position kinematics (continuous: the previous value is
  // the hint), or the robot's joints. Also for disabled tasks, so that chi_f stays continuous
  // and a generator started later starts from where the task really is.
  Status measure(Task& t) noexcept {
    if (t.feature) {
      t.T = pose(t.o1).inverse() * pose(t.o2);
      const kin::VkcIkResult ik = t.vkc->inverse(t.T, t.chi);
      if (ik.status == kin::VkcStatus::NotFinite || ik.status == kin::VkcStatus::WrongSize) {
        return fail(StatusCode::KinematicsFailed, "VKC inverse position kinematics failed");
      }
      for (int i = 0; i < t.m; ++i) t.y[i] = t.chi[i];
      t.dist = t.T.translation().norm();
      t.angle = Eigen::AngleAxisd(t.T.linear()).angle();
    } else {
      const Entity& e = entities[t.robot];
      for (int i = 0; i < t.m; ++i) {
        t.y[i] = q[e.offset + i];
        t.ydot[i] = qdot[e.offset + i];
      }
    }
    return {};
  }

  // Setpoints, the CC, and the task's rows in the solver problem (after measure()).
  Status task_rows(Task& t) noexcept {
    if (t.feature) {
      const Eigen::Isometry3d& T1 = pose(t.o1);
      const Eigen::Isometry3d& T2 = pose(t.o2);
      t.vkc->jacobian(t.chi, t.Jf);
      // J_f in world coordinates, about o2's origin (the reference point of the loop closure).
      const Eigen::Matrix3d R1 = T1.linear();
      t.Jf.topRows<3>() = R1 * t.Jf.topRows<3>();
      t.Jf.bottomRows<3>() = R1 * t.Jf.bottomRows<3>();
      // H: thresholded SVD pseudo-inverse of J_f.
      if (!solver::pseudo_inverse(t.Jf, t.svd_threshold, t.H))
        return fail(StatusCode::Singular, "the SVD of a VKC's J_f did not converge");
      // J_q: the robots' twists of o2 relative to o1, both about o2's origin:
      // J(o1) qdot + J_f chidot = J(o2) qdot  =>  chidot = H (J(o2) - J(o1)) qdot.
      frame_jacobian(t.o1, t.J1);
      kin::change_reference_point(t.J1, T1.translation(), T2.translation());
      frame_jacobian(t.o2, t.J2);
      t.Jq = t.J2 - t.J1;
      t.A.noalias() = t.H * t.Jq;  // C_f = I, C_q = 0: A = C_q - C_f H J_q (J_q = J(o1) - J(o2))
    }
    // Setpoints: the generator's, or "stay where you are" until one is started.
    const Generator* g = t.generator >= 0 ? &generators[t.generator] : nullptr;
    if (g && g->started) {
      std::copy(g->g->position().begin(), g->g->position().end(), t.y_d.begin());
      std::copy(g->g->velocity().begin(), g->g->velocity().end(), t.ydot_ff.begin());
    } else if (!t.cc->has_own_setpoint()) {
      std::copy(t.y.begin(), t.y.end(), t.y_d.begin());
      std::fill(t.ydot_ff.begin(), t.ydot_ff.end(), 0.0);
    }
    const CcInput in{t.y, t.y_d, t.ydot_ff,
                     t.feature ? std::span<const double>() : std::span<const double>(t.ydot)};
    const CcOutput out{t.ydot_d, t.error, t.w};
    const Status r = t.cc->compute(in, out);
    if (!r.ok()) return r;

    if (t.feature) {
      Eigen::Isometry3d Td;
      Eigen::Map<const Eigen::VectorXd> yd(t.y_d.data(), t.m);
      t.vkc->forward(yd, Td);
      t.pos_err = (Td.translation() - t.T.translation()).norm();
      t.rot_err = Eigen::AngleAxisd(Td.linear().transpose() * t.T.linear()).angle();
    } else {
      double worst = 0.0;
      for (double e : t.error) worst = std::max(worst, std::abs(e));
      t.pos_err = worst;
      t.rot_err = 0.0;
    }

    if (t.sparse) {
      // One block per row, active only while the row has weight: an empty level costs the
      // solver nothing (the joint-limit task is idle far from the limits).
      for (int i = 0; i < t.m; ++i) {
        const int b = t.blocks[t.level] + i;
        const double wi = t.w[i] * t.weight;
        problem->set_active(b, wi > 0.0);
        if (wi == 0.0) continue;
        problem->weight(b)[0] = wi;
        problem->ydot(b)[0] = t.ydot_d[i];
        auto A = problem->A(b);
        if (t.feature) {
          A.row(0) = t.A.row(i).cwiseProduct(joint_scale.transpose());
        } else {
          A.row(0).setZero();
          const int col = entities[t.robot].offset + i;
          A(0, col) = joint_scale[col];
        }
      }
      return {};
    }
    const int b = t.blocks[t.level];
    auto A = problem->A(b);
    auto ydot = problem->ydot(b);
    auto w = problem->weight(b);
    for (int i = 0; i < t.m; ++i) {
      const double wi = t.w[i] * t.weight;
      w[i] = wi;
      ydot[i] = t.ydot_d[i];
      if (wi == 0.0) {
        // A weightless row would still take its null space in WDLS: drop it.
        A.row(i).setZero();
        ydot[i] = 0.0;
      } else if (t.feature) {
        A.row(i) = t.A.row(i).cwiseProduct(joint_scale.transpose());
      } else {
        A.row(i).setZero();
        const int col = entities[t.robot].offset + i;
        A(i, col) = joint_scale[col];
      }
    }
    return {};
  }

  // Switches the blocks of task t in `level` on or off.
  void activate(Task& t, int level, bool on) noexcept {
    const int nb = t.sparse ? t.m : 1;
    for (int k = 0; k < nb; ++k) problem->set_active(t.blocks[level] + k, on);
  }

  void monitor(int ti) noexcept {
    Task& t = tasks[ti];
    const Generator* g = t.generator >= 0 ? &generators[t.generator] : nullptr;
    bool now = t.enabled && t.weight > 0.0 && (g == nullptr || (g->started && g->g->finished()));
    if (t.feature) {
      now = now && t.pos_err <= t.tolerance.position && t.rot_err <= t.tolerance.orientation;
    } else {
      now = now && t.pos_err <= t.tolerance.joint;
    }
    if (now && !t.converged) queue(t.converged_event);
    t.converged = now;
  }

  // The application-level statechart reached a state it cannot leave.
  bool finished() const noexcept {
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
  bool in_emergency() const noexcept {
    if (app_chart < 0 || emergency_state == fsm::kNoNode) return false;
    return charts[app_chart].chart->active_leaf() == emergency_state;
  }
  // The application chart's lifecycle end states: the root's children named by the lifecycle
  // (kLifecycleStopped, kLifecycleEmergency), as node ids compared each cycle.
  void resolve_lifecycle() noexcept {
    if (app_chart < 0) return;
    const fsm::ChartModel& cm = charts[app_chart].chart->model();
    for (std::size_t i = 0; i < cm.nodes.size(); ++i) {
      if (cm.nodes[i].parent != 0) continue;
      if (cm.nodes[i].name == kLifecycleStopped) stopped_state = static_cast<fsm::NodeId>(i);
      if (cm.nodes[i].name == kLifecycleEmergency) emergency_state = static_cast<fsm::NodeId>(i);
    }
  }
  Status outcome() const noexcept {
    if (!finished()) return {StatusCode::Working};
    if (in_emergency()) {
      return fail(StatusCode::Emergency, "the application entered its emergency state");
    }
    return {StatusCode::Finished};
  }

  // Events of this cycle: the driver, then every chart, until all are idle.
  void process_events() {
    if (dropped > 0) {
      runtime_diags.warning("", std::to_string(dropped) + " events raised in one cycle beyond the "
                                    "event queue's capacity were dropped at t=" +
                                    std::to_string(time) + " s");
      dropped = 0;
    }
    in_step = true;
    for (std::size_t k = 0; k < pending.size(); ++k) {
      const Pending p = pending[k];
      log_event(p.event);
      if (!p.from_driver) to_driver(p.event);  // may queue more (e_grasped)
      if (!charts.empty()) bus.raise(event_names[p.event], "all");
    }
    pending.clear();
    if (!charts.empty()) {
      bus.run_all();
      for (ChartSlot& s : charts) runtime_diags.append(s.chart->take_diagnostics());
    }
    in_step = false;
    if (!pending.empty()) process_events();  // raised by actions through the engine
  }
};

// deploy.cpp
void build_driver_context(Engine::Impl& E);
// chart_api.cpp: the itasc.* functions statecharts call, and the charts of the model.
void install_chart_api(Engine::Impl& E);
void load_charts(Engine::Impl& E, const model::Model& m, Diagnostics& diags);

}  // namespace itasc::runtime
