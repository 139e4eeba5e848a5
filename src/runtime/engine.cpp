#include "itasc/runtime/engine.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>

#include "itasc/core/source.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/dsl/loader.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"
#include "itasc/kinematics/catalog.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/task_math.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::runtime {

namespace kin = itasc::kinematics;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat6F = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kin::kMaxVkcDof>;
using MatF6 = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kin::kMaxVkcDof, 6>;

// ---------------------------------------------------------------------------------------------
// Inline config tables.

namespace {

PropertyNode node_of(const dsl::Value& v, const std::string& name, const std::string& path,
                     Diagnostics& diags, bool& ok) {
  PropertyNode n;
  n.name = name;
  n.where = v.where;
  switch (v.kind) {
    case dsl::ValueKind::Number:
      n.type = "number";
      if (v.integer) {
        n.kind = PropertyNode::Kind::Integer;
        n.integer = static_cast<long long>(v.number);
      } else {
        n.kind = PropertyNode::Kind::Real;
        n.real = v.number;
      }
      break;
    case dsl::ValueKind::Boolean:
      n.type = "bool";
      n.kind = PropertyNode::Kind::Boolean;
      n.boolean = v.boolean;
      break;
    case dsl::ValueKind::String:
      n.type = "string";
      n.kind = PropertyNode::Kind::Text;
      n.text = v.string;
      break;
    case dsl::ValueKind::Table:
      n.type = "table";
      if (!v.fields.empty()) {
        n.kind = PropertyNode::Kind::Struct;
        for (const dsl::Field& f : v.fields) {
          n.children.push_back(node_of(f.value, f.key, path + "." + f.key, diags, ok));
          n.children.back().where = f.where.known() ? f.where : f.value.where;
        }
      } else {
        n.kind = PropertyNode::Kind::Array;
        for (std::size_t i = 0; i < v.array.size(); ++i) {
          n.children.push_back(node_of(v.array[i], "[" + std::to_string(i + 1) + "]",
                                       path + "[" + std::to_string(i + 1) + "]", diags, ok));
        }
      }
      break;
    default:
      diags.error(path, "a property value must be a number, a string, a boolean or a table, not a " +
                            std::string(v.type_name()),
                  v.where);
      ok = false;
      n.kind = PropertyNode::Kind::Struct;
      n.type = std::string(v.type_name());
      break;
  }
  return n;
}

}  // namespace

PropertySource inline_properties(const dsl::Value& table, std::string model_path,
                                 Diagnostics& diags) {
  PropertySource src;
  src.origin = "inline table";
  src.model_path = std::move(model_path);
  src.where = table.where;
  bool ok = true;
  for (const dsl::Field& f : table.fields) {
    PropertyNode n = node_of(f.value, f.key, src.model_path + "." + f.key, diags, ok);
    if (f.where.known()) n.where = f.where;
    src.properties.push_back(std::move(n));
  }
  for (std::size_t i = 0; i < table.array.size(); ++i) {
    diags.error(src.model_path + "[" + std::to_string(i + 1) + "]",
                "an inline config table holds named properties (name = value), not a list entry",
                table.array[i].where);
  }
  return src;
}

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
    double tol_pos = 0.001, tol_rot = 0.01, tol_joint = 0.01;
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
    std::string last_leaf;
  };
  struct Observer final : fsm::ChartObserver {
    Impl* impl = nullptr;
    void on_enter(const fsm::Chart& chart, fsm::NodeId state) override {
      const fsm::Node& n = chart.model().nodes[static_cast<std::size_t>(state)];
      if (!n.is_leaf()) return;
      for (ChartSlot& s : impl->charts) {
        if (s.chart.get() != &chart) continue;
        TransitionRecord r{impl->time, s.name, s.last_leaf, n.fqn};
        s.last_leaf = n.fqn;
        impl->transitions.push_back(r);
        if (impl->on_transition) impl->on_transition(impl->transitions.back());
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
  // holds it: it follows the tool frame along the joint's axis (context.grasp_pairs order).
  struct Hold {
    int entity = -1, qi = -1;  // the object entity and its joint
    bool active = false;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    double q0 = 0.0;
  };
  std::vector<Hold> holds;
  EventSink sink;  // the driver's events into the queue
  bool started = false;

  std::vector<std::string> event_names;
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
  std::vector<TransitionRecord> transitions;
  std::vector<EventRecord> events;
  std::function<void(const TransitionRecord&)> on_transition;
  Diagnostics runtime_diags;
  bool in_step = false;

  Outcome set_enabled(std::string_view task, bool on);
  Outcome set_weight(std::string_view task, double w);
  Outcome set_priority(std::string_view task, int p);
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
        h.p0 = p0;
        h.q0 = object_q[pair.object_joint];
      }
      h.active = held;
      if (!h.active) continue;
      const Eigen::Vector3d p = pose(frame_refs[pair.tool_frame]).translation();
      if (!p.allFinite()) return fail(StatusCode::NotFinite, "grasp point not finite");
      const int j = pair.object_joint;
      object_q[j] = follow_grasp(h.q0, h.axis, h.p0, p, object_lower[j], object_upper[j]);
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
      now = now && t.pos_err <= t.tol_pos && t.rot_err <= t.tol_rot;
    } else {
      now = now && t.pos_err <= t.tol_joint;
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
    // The lifecycle's end states (paper fig. 3): stopped, or emergency.
    const std::string& name = c.model().nodes[leaf].name;
    if (c.model().nodes[leaf].parent == 0 && (name == "stopped" || name == "emergency")) {
      return true;
    }
    // Else final: no transition leaves the active leaf or any of its ancestors below the root.
    for (fsm::NodeId n = leaf; n != fsm::kNoNode; n = c.model().nodes[n].parent) {
      if (c.model().nodes[n].parent == fsm::kNoNode) break;
      if (!c.model().nodes[n].out.empty()) return false;
    }
    return true;
  }
  bool in_emergency() const noexcept {
    if (app_chart < 0) return false;
    const fsm::Chart& c = *charts[app_chart].chart;
    const fsm::NodeId leaf = c.active_leaf();
    return leaf != fsm::kNoNode && c.model().nodes[leaf].name == "emergency";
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
      events.push_back({time, event_names[p.event]});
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

// ---------------------------------------------------------------------------------------------
// Deployment.

namespace {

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
                     Diagnostics& diags, std::string_view what = "initial position") {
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
    if (what == "initial position" && (v.reals[k] < lo || v.reals[k] > hi)) {
      diags.error(v.model_path,
                  std::string(what) + " " + std::to_string(v.reals[k]) + " of joint '" + v.texts[k] +
                      "' is outside its limits [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]",
                  v.where);
      continue;
    }
    q[idx] = v.reals[k];
  }
}

}  // namespace

// The scene as a driver sees it: entities, joints, the frames of every task and entity root, and
// the graspable pairs (a robot frame and an object frame of one task, the object frame moved by
// a prismatic object joint).
static void build_driver_context(Engine::Impl& E) {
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
        // The nearest prismatic joint that moves the object frame.
        int joint = -1;
        for (int qi : e.model.frame_support(o.frame)) {
          if (e.model.q_joint(qi).type == kin::JointType::Prismatic) joint = qi;
        }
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

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;

std::unique_ptr<Engine> Engine::deploy(const model::Model& m, const DeployOptions& options,
                                       Diagnostics& diags) {
  const Registry& reg = options.registry ? *options.registry : builtin_registry();
  Deployer dep{m, reg, diags};
  auto impl = std::make_unique<Impl>();
  Impl& E = *impl;
  E.model = &m;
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
    const std::optional<std::string> urdf = kin::urdf_for_entity(c.type, urdf_uri, m.base_dir);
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
      } else if (!e.model.frame_support(*f).empty()) {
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
        apply_positions(e.model, *v, tmp, diags, "joint weight");
        std::copy(tmp.data(), tmp.data() + tmp.size(), jw.begin());
      }
      for (int i = 0; i < e.model.nq(); ++i) {
        E.joint_names.push_back(name + "." + e.model.q_names()[i]);
        E.lower.push_back(e.model.lower_limits()[i]);
        E.upper.push_back(e.model.upper_limits()[i]);
        E.vmax.push_back(e.model.velocity_limits()[i] * (t ? scale : 1.0));
        joint_weight.push_back(jw[i]);
        E.q.push_back(e.q[i]);
      }
    } else {
      e.offset = n_obj;
      n_obj += e.model.nq();
      for (int i = 0; i < e.model.nq(); ++i) {
        E.object_joint_names.push_back(name + "." + e.model.q_names()[i]);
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
    if (cfg.find("position_tolerance")) t.tol_pos = cfg.real("position_tolerance");
    if (cfg.find("orientation_tolerance")) t.tol_rot = cfg.real("orientation_tolerance");
    if (cfg.find("tolerance")) t.tol_joint = cfg.real("tolerance");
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

  // Events.
  for (Impl::Task& t : E.tasks) t.converged_event = E.intern("e_" + t.name + "_converged");
  for (Impl::Generator& g : E.generators) g.finished_event = E.intern("e_" + g.name + "_finished");
  E.pending.reserve(4 * (E.tasks.size() + E.generators.size()) + 64);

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
  for (int i = 0; i < E.n; ++i) {
    E.problem->joint_weight[i] = 1.0;
    E.joint_scale[i] = 1.0 / std::sqrt(joint_weight[i]);
  }
  E.solver = solver_type->make_solver(solver_cfg, *E.layout);
  E.uses_bounds = solver_type->hard_joint_bounds;
  E.limits.q_min = Eigen::Map<const Eigen::VectorXd>(E.lower.data(), E.n);
  E.limits.q_max = Eigen::Map<const Eigen::VectorXd>(E.upper.data(), E.n);
  E.limits.qdot_max = Eigen::Map<const Eigen::VectorXd>(E.vmax.data(), E.n);
  E.limits.margin = solver_cfg.find("joint_limit_margin") ? solver_cfg.real("joint_limit_margin")
                                                          : kJointLimitMargin;
  E.limits.gain =
      solver_cfg.find("joint_limit_gain") ? solver_cfg.real("joint_limit_gain") : kJointLimitGain;

  // Statecharts.
  if (options.load_statecharts) {
    E.host = std::make_unique<fsm::FsmHost>(m.base_dir);
    Impl* ip = &E;
    auto name_arg = [](const fsm::HostCall& c, std::size_t i) -> const std::string* {
      if (c.args.size() <= i) return nullptr;
      return std::get_if<std::string>(&c.args[i]);
    };
    auto num_arg = [](const fsm::HostCall& c, std::size_t i) -> const double* {
      if (c.args.size() <= i) return nullptr;
      return std::get_if<double>(&c.args[i]);
    };
    auto reply = [](const Outcome& r) {
      return r.ok() ? fsm::HostReply::ok() : fsm::HostReply::fail(r.message);
    };
    E.host->register_function("itasc.enable_task", [ip, name_arg, reply](const fsm::HostCall& c) {
      const std::string* t = name_arg(c, 0);
      if (!t) return fsm::HostReply::fail("itasc.enable_task(task): task name expected");
      return reply(ip->set_enabled(*t, true));
    });
    E.host->register_function("itasc.disable_task", [ip, name_arg, reply](const fsm::HostCall& c) {
      const std::string* t = name_arg(c, 0);
      if (!t) return fsm::HostReply::fail("itasc.disable_task(task): task name expected");
      return reply(ip->set_enabled(*t, false));
    });
    E.host->register_function(
        "itasc.set_weight", [ip, name_arg, num_arg, reply](const fsm::HostCall& c) {
          const std::string* t = name_arg(c, 0);
          const double* w = num_arg(c, 1);
          if (!t || !w) return fsm::HostReply::fail("itasc.set_weight(task, weight) expected");
          return reply(ip->set_weight(*t, *w));
        });
    E.host->register_function(
        "itasc.set_priority", [ip, name_arg, num_arg, reply](const fsm::HostCall& c) {
          const std::string* t = name_arg(c, 0);
          const double* p = num_arg(c, 1);
          if (!t || !p) return fsm::HostReply::fail("itasc.set_priority(task, priority) expected");
          return reply(ip->set_priority(*t, static_cast<int>(*p)));
        });
    E.host->register_function(
        "itasc.start_generator", [ip, name_arg, reply](const fsm::HostCall& c) {
          const std::string* g = name_arg(c, 0);
          if (!g) return fsm::HostReply::fail("itasc.start_generator(name): name expected");
          return reply(ip->start_gen(*g));
        });
    E.host->register_function("itasc.stop_generator", [ip, name_arg, reply](const fsm::HostCall& c) {
      const std::string* g = name_arg(c, 0);
      if (!g) return fsm::HostReply::fail("itasc.stop_generator(name): name expected");
      return reply(ip->stop_gen(*g));
    });
    E.host->register_function("itasc.set_goal", [ip, name_arg, reply](const fsm::HostCall& c) {
      const std::string* g = name_arg(c, 0);
      if (!g) return fsm::HostReply::fail("itasc.set_goal(name, v1, v2, ...): name expected");
      std::vector<double> goal;
      for (std::size_t i = 1; i < c.args.size(); ++i) {
        const double* v = std::get_if<double>(&c.args[i]);
        if (!v) return fsm::HostReply::fail("itasc.set_goal: goal values must be numbers");
        goal.push_back(*v);
      }
      return reply(ip->goal(*g, goal));
    });
    E.host->register_function("itasc.time", [ip](const fsm::HostCall&) {
      return fsm::HostReply::ok(ip->time);
    });
    E.host->register_function(
        "itasc.task_error", [ip, name_arg](const fsm::HostCall& c) {
          const std::string* t = name_arg(c, 0);
          const int ti = t ? ip->find_task(*t) : -1;
          if (ti < 0) {
            return fsm::HostReply::fail(
                ip->unknown("task", t ? *t : std::string(), ip->task_names()));
          }
          return fsm::HostReply::ok(ip->tasks[ti].pos_err);
        });
    E.bus.install(*E.host);
    // itasc.raise also reaches the driver: wrap the bus's function.
    E.host->register_function("itasc.raise", [ip, name_arg](const fsm::HostCall& c) {
      const std::string* ev = name_arg(c, 0);
      if (!ev) return fsm::HostReply::fail("itasc.raise(event [, target]): event name expected");
      const std::string* target = name_arg(c, 1);
      if (ip->bus.raise(*ev, target ? *target : std::string_view("all"), c.chart) ==
          fsm::RaiseStatus::UnknownTarget) {
        std::string known;
        for (const std::string& n : ip->bus.target_names()) known += (known.empty() ? "" : ", ") + n;
        return fsm::HostReply::fail("itasc.raise: unknown target '" + *target +
                                    "' (known: " + known + ")");
      }
      ip->events.push_back({ip->time, *ev});
      ip->to_driver(ip->intern(*ev));  // its answers (e_grasped) are queued for after this step
      return fsm::HostReply::ok();
    });
    E.host->declare_events(E.event_names);
    fsm::ChartLoadOptions lo;
    lo.external_events = E.event_names;
    auto load = [&](const std::optional<model::FsmRef>& ref, fsm::ChartLevel level, std::string name) {
      if (!ref) return;
      std::unique_ptr<fsm::Chart> chart = E.host->load(ref->file, diags, lo);
      if (!chart) return;
      chart->add_observer(&E.observer);
      E.bus.attach(*chart, level, name);
      E.charts.push_back({std::move(name), std::move(chart), {}});
    };
    load(m.application.fsm, fsm::ChartLevel::Application, "application");
    if (m.application.fsm && !E.charts.empty()) E.app_chart = 0;
    load(m.itasc.fsm, fsm::ChartLevel::Itasc, "itasc");
    for (const model::Task& t : m.tasks) load(t.fsm, fsm::ChartLevel::Task, t.name);
  }
  if (diags.count(Severity::Error) > errors_before) return nullptr;
  return std::unique_ptr<Engine>(new Engine(std::move(impl)));
}

// ---------------------------------------------------------------------------------------------
// Run-time changes (static helpers so that host functions can reach them through Impl).

Outcome Engine::Impl::set_enabled(std::string_view task, bool on) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  Impl::Task& t = E.tasks[ti];
  t.enabled = on;
  t.converged = false;
  E.activate(t, t.level, on && t.weight > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::set_weight(std::string_view task, double w) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  if (!(w >= 0.0) || !std::isfinite(w)) {
    return Outcome::failure("weight of task '" + std::string(task) +
                            "' must be a finite number >= 0");
  }
  Impl::Task& t = E.tasks[ti];
  t.weight = w;
  E.activate(t, t.level, t.enabled && w > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::set_priority(std::string_view task, int p) {
  Impl& E = *this;
  const int ti = E.find_task(task);
  if (ti < 0) return Outcome::failure(E.unknown("task", task, E.task_names()));
  const auto it = std::find(E.priorities.begin(), E.priorities.end(), p);
  if (it == E.priorities.end()) {
    std::string levels;
    for (int x : E.priorities) levels += (levels.empty() ? "" : ", ") + std::to_string(x);
    return Outcome::failure("priority " + std::to_string(p) +
                            " is not a level of this model (levels: " + levels + ")");
  }
  Impl::Task& t = E.tasks[ti];
  E.activate(t, t.level, false);
  t.level = static_cast<int>(it - E.priorities.begin());
  t.priority = p;
  E.activate(t, t.level, t.enabled && t.weight > 0.0);
  return Outcome::success();
}

Outcome Engine::Impl::start_gen(std::string_view g) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  const Status s = E.start_generator_at(gi);
  if (!s.ok()) return Outcome::failure(s.reason, s.code);
  return Outcome::success();
}

Outcome Engine::Impl::stop_gen(std::string_view g) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  E.generators[gi].g->stop();
  return Outcome::success();
}

Outcome Engine::Impl::goal(std::string_view g, std::span<const double> v) {
  Impl& E = *this;
  const int gi = E.find_generator(g);
  if (gi < 0) return Outcome::failure(E.unknown("setpoint generator", g, E.generator_names()));
  const Status r = E.generators[gi].g->set_goal(v);
  if (!r.ok()) return Outcome::failure(r.reason, r.code);
  E.generators[gi].was_finished = false;
  E.tasks[E.generators[gi].task].converged = false;
  return Outcome::success();
}

Outcome Engine::set_task_enabled(std::string_view task, bool enabled) {
  return impl_->set_enabled(task, enabled);
}
Outcome Engine::set_task_weight(std::string_view task, double weight) {
  return impl_->set_weight(task, weight);
}
Outcome Engine::set_task_priority(std::string_view task, int priority) {
  return impl_->set_priority(task, priority);
}
Outcome Engine::start_generator(std::string_view g) { return impl_->start_gen(g); }
Outcome Engine::stop_generator(std::string_view g) { return impl_->stop_gen(g); }
Outcome Engine::set_generator_goal(std::string_view g, std::span<const double> v) {
  return impl_->goal(g, v);
}

void Engine::raise(std::string_view event) {
  impl_->queue(impl_->intern(event));
  if (!impl_->in_step) impl_->process_events();
}

// ---------------------------------------------------------------------------------------------
// The cycle.

Measured Engine::make_measured() const {
  const Impl& E = *impl_;
  Measured m;
  m.q = E.q;
  m.qdot.assign(E.q.size(), 0.0);
  m.object_q = E.object_q;
  m.object_q_measured.assign(E.object_q.size(), 0);
  m.grasped.assign(E.context.grasp_pairs.size(), 0);
  return m;
}

Command Engine::make_command() const {
  Command c;
  c.qdot.assign(impl_->q.size(), 0.0);
  return c;
}

const DriverContext& Engine::driver_context() const noexcept { return impl_->context; }
DriverView Engine::driver_view() const noexcept { return impl_->view(); }
void Engine::connect(Driver* driver) noexcept { impl_->driver = driver; }
std::string_view Engine::driver_type() const noexcept {
  return impl_->driver_type ? std::string_view(impl_->driver_type->name) : std::string_view();
}

namespace {

// "This Measured belongs to this engine": the sizes make_measured() gave it.
Status check_measured(const Engine::Impl& E, const Measured& m) noexcept {
  const std::size_t n = E.q.size(), no = E.object_q.size();
  if (m.q.size() != n || m.qdot.size() != n) {
    return fail(StatusCode::WrongSize,
                "Measured: q and qdot must have Engine::joint_names().size() entries (use "
                "Engine::make_measured())");
  }
  if (m.object_q.size() != no || m.object_q_measured.size() != no) {
    return fail(StatusCode::WrongSize,
                "Measured: object_q and object_q_measured must have "
                "Engine::object_joint_names().size() entries (use Engine::make_measured())");
  }
  if (m.grasped.size() != E.context.grasp_pairs.size()) {
    return fail(StatusCode::WrongSize,
                "Measured: grasped must have one entry per grasp pair (use "
                "Engine::make_measured())");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(m.q[i]) || !std::isfinite(m.qdot[i])) {
      return fail(StatusCode::NotFinite, "Measured: joint position or velocity not finite",
                  static_cast<int>(i));
    }
  }
  for (std::size_t j = 0; j < no; ++j) {
    if (m.object_q_measured[j] && !std::isfinite(m.object_q[j])) {
      return fail(StatusCode::NotFinite, "Measured: object joint position not finite",
                  static_cast<int>(j));
    }
  }
  return {};
}

}  // namespace

Status Engine::start(const Measured& measured) {
  Impl& E = *impl_;
  Status r = check_measured(E, measured);
  if (!r.ok()) return r;
  std::copy(measured.q.begin(), measured.q.end(), E.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), E.qdot.begin());
  if (!E.sink) {
    Impl* ip = &E;
    E.sink = [ip](std::string_view ev) { ip->queue(ip->intern(ev), true); };
  }
  // Outputs at the initial configuration, so that generators started while entering start
  // from where the tasks are.
  r = E.kinematics(&measured);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok()) r = E.task_rows(t);
    if (!r.ok()) return r;
  }
  E.started = true;
  E.in_step = true;
  if (!E.charts.empty()) {
    E.bus.run_all();
    for (Impl::ChartSlot& s : E.charts) E.runtime_diags.append(s.chart->take_diagnostics());
  }
  E.in_step = false;
  if (!E.pending.empty()) E.process_events();
  return E.outcome();
}

Status Engine::update(const Measured& measured, Command& command) noexcept {
  Impl& E = *impl_;
  if (!E.started) return fail(StatusCode::NotConfigured, "Engine::update before Engine::start");
  if (command.qdot.size() != E.q.size()) {
    return fail(StatusCode::WrongSize,
                "Command: qdot must have Engine::joint_names().size() entries (use "
                "Engine::make_command())");
  }
  std::fill(command.qdot.begin(), command.qdot.end(), 0.0);
  Status r = check_measured(E, measured);
  if (!r.ok()) return r;
  std::copy(measured.q.begin(), measured.q.end(), E.q.begin());
  std::copy(measured.qdot.begin(), measured.qdot.end(), E.qdot.begin());
  r = E.kinematics(&measured);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok() && t.enabled) r = E.task_rows(t);
    if (!r.ok()) return {r.code, r.reason, static_cast<int>(&t - E.tasks.data())};
  }
  if (E.uses_bounds) {
    Eigen::Map<const Eigen::VectorXd> qv(E.q.data(), E.n);
    solver::set_joint_bounds(*E.problem, qv, E.limits, E.period);
    E.problem->qdot_min.array() /= E.joint_scale.array();
    E.problem->qdot_max.array() /= E.joint_scale.array();
  }
  const solver::Status s = E.solver->solve(*E.problem, E.qdot_cmd);
  E.qdot_cmd.array() *= E.joint_scale.array();
  if (s.code == solver::StatusCode::InvalidInput || s.code == solver::StatusCode::NotSupported ||
      !E.qdot_cmd.allFinite()) {
    return fail(StatusCode::SolverFailed, s.reason.data(), s.level);
  }
  // Keep every joint within its (scaled) velocity limit by slowing the whole motion down
  // uniformly: the direction the tasks asked for is kept.
  double scale = 1.0;
  for (int i = 0; i < E.n; ++i) {
    const double v = std::abs(E.qdot_cmd[i]);
    if (v * scale > E.vmax[i]) scale = E.vmax[i] / v;
  }
  scale *= 1.0 - 1e-12;  // stay inside the limit after rounding
  if (scale < 1.0) E.qdot_cmd *= scale;
  for (int i = 0; i < E.n; ++i) {
    E.qdot[i] = E.qdot_cmd[i];
    command.qdot[i] = E.qdot_cmd[i];
  }

  for (std::size_t gi = 0; gi < E.generators.size(); ++gi) {
    Impl::Generator& g = E.generators[gi];
    if (!g.started) continue;
    r = g.g->step(E.period);
    if (!r.ok()) return {r.code, r.reason, static_cast<int>(gi)};
    if (g.g->finished() && !g.was_finished) E.queue(g.finished_event);
    g.was_finished = g.g->finished();
  }
  for (std::size_t i = 0; i < E.tasks.size(); ++i) E.monitor(static_cast<int>(i));
  E.time += E.period;
  if (!E.pending.empty()) {
    try {
      E.process_events();
    } catch (...) {
      return fail(StatusCode::DriverFailed, "statechart step failed (out of memory?)");
    }
  }
  return E.outcome();
}

Status Engine::set_configuration(std::span<const double> q) {
  Impl& E = *impl_;
  if (q.size() != E.q.size()) {
    return fail(StatusCode::WrongSize, "set_configuration: q must have one entry per joint");
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) return fail(StatusCode::NotFinite, "set_configuration: q not finite");
    E.q[i] = std::clamp(q[i], E.lower[i], E.upper[i]);
    E.qdot[i] = 0.0;
  }
  Status r = E.kinematics(nullptr);
  if (!r.ok()) return r;
  for (Impl::Task& t : E.tasks) {
    r = E.measure(t);
    if (r.ok()) r = E.task_rows(t);
    if (!r.ok()) return r;
  }
  return {};
}

Eigen::MatrixXd Engine::task_rows(std::size_t i) const {
  const Impl::Task& t = impl_->tasks[i];
  if (t.feature) return t.A;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(t.m, impl_->n);
  const int offset = impl_->entities[t.robot].offset;
  for (int k = 0; k < t.m; ++k) A(k, offset + k) = 1.0;
  return A;
}

// ---------------------------------------------------------------------------------------------
// Introspection.

double Engine::time() const noexcept { return impl_->time; }
double Engine::period() const noexcept { return impl_->period; }

std::string_view Engine::final_state() const noexcept {
  const Impl& E = *impl_;
  if (E.app_chart < 0) return {};
  return E.charts[E.app_chart].chart->active_leaf_fqn();
}

bool Engine::finished() const noexcept { return impl_->finished(); }

bool Engine::completed() const noexcept { return impl_->finished() && !impl_->in_emergency(); }

std::span<const std::string> Engine::joint_names() const noexcept { return impl_->joint_names; }
std::span<const double> Engine::q() const noexcept { return impl_->q; }
std::span<const double> Engine::qdot() const noexcept { return impl_->qdot; }
std::span<const std::string> Engine::object_joint_names() const noexcept {
  return impl_->object_joint_names;
}
std::span<const double> Engine::object_q() const noexcept { return impl_->object_q; }
std::span<const double> Engine::lower_limits() const noexcept { return impl_->lower; }
std::span<const double> Engine::upper_limits() const noexcept { return impl_->upper; }
std::size_t Engine::task_count() const noexcept { return impl_->tasks.size(); }

TaskView Engine::task(std::size_t i) const noexcept {
  const Impl::Task& t = impl_->tasks[i];
  TaskView v;
  v.name = t.name;
  v.feature_space = t.feature;
  v.enabled = t.enabled;
  v.weight = t.weight;
  v.priority = t.priority;
  v.y = t.y;
  v.y_d = t.y_d;
  v.ydot_d = t.ydot_d;
  v.error = t.error;
  v.position_error = t.pos_err;
  v.orientation_error = t.rot_err;
  v.distance = t.dist;
  v.angle = t.angle;
  return v;
}

std::vector<std::string> Engine::active_states() const {
  std::vector<std::string> out;
  for (const Impl::ChartSlot& s : impl_->charts) {
    out.push_back(s.name + ": " + std::string(s.chart->active_leaf_fqn()));
  }
  return out;
}

std::vector<std::string> Engine::chart_names() const {
  std::vector<std::string> out;
  for (const Impl::ChartSlot& s : impl_->charts) out.push_back(s.name);
  return out;
}

const solver::Solver& Engine::solver() const noexcept { return *impl_->solver; }
const std::vector<TransitionRecord>& Engine::transitions() const noexcept {
  return impl_->transitions;
}
const std::vector<EventRecord>& Engine::events() const noexcept { return impl_->events; }
void Engine::on_transition(std::function<void(const TransitionRecord&)> fn) {
  impl_->on_transition = std::move(fn);
}
const Diagnostics& Engine::runtime_diagnostics() const noexcept { return impl_->runtime_diags; }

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
