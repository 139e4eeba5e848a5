#include "itasc/runtime/registry.hpp"

#include "itasc/runtime/compliance.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/solver/solver.hpp"
#include "tracing_types.hpp"

namespace itasc::runtime {

void Registry::add(ComponentType t) {
  for (ComponentType& e : types_) {
    if (e.name == t.name) {
      e = std::move(t);
      return;
    }
  }
  types_.push_back(std::move(t));
}

const ComponentType* Registry::find(std::string_view name) const {
  for (const ComponentType& t : types_) {
    if (t.name == name) return &t;
  }
  for (const ComponentType& t : types_) {
    for (const std::string& a : t.aliases) {
      if (a == name) return &t;
    }
  }
  return nullptr;
}

std::vector<std::string> Registry::names(model::ComponentKind kind) const {
  std::vector<std::string> out;
  for (const ComponentType& t : types_) {
    if (t.kind == kind) out.push_back(t.name);
  }
  return out;
}

model::Catalog Registry::catalog() const {
  model::Catalog c;
  for (const ComponentType& t : types_) c.add({t.name, t.kind, t.description, t.aliases, t.urdf});
  return c;
}

namespace {

using K = model::ComponentKind;
using V = ValueType;

std::vector<PropertySpec> entity_properties(bool robot) {
  std::vector<PropertySpec> p;
  p.push_back(PropertySpec("urdf", V::Text)
                  .no_default()
                  .described("file:// URI of the URDF (default: the shipped model of the type)"));
  p.push_back(PropertySpec("root_link", V::Text)
                  .no_default()
                  .described("link placed at the SceneElement location (default: the URDF root); "
                             "must be rigidly attached to the root"));
  p.push_back(PropertySpec("initial_configuration", V::RealMap)
                  .no_default()
                  .described("initial joint positions by joint name (default: the URDF's)"));
  p.push_back(frames_property());  // (tracing) frames at a fixed offset from a link
  if (!robot) {
    // (comanip) A free body (a tray, a bar): grasped, it moves rigidly with the gripper.
    p.push_back(PropertySpec("carried", V::Boolean)
                    .default_to(0.0)
                    .described("a gripper that grasps one of its frames carries the whole object "
                               "rigidly (a tray, a bar; default: the object moves only by its "
                               "joints)"));
  }
  if (robot) {
    p.push_back(PropertySpec("velocity_limit_scale", V::Real)
                    .default_to(1.0)
                    .at_least(1e-6)
                    .at_most(1.0)
                    .described("fraction of the URDF velocity limits the engine allows"));
    p.push_back(PropertySpec("acceleration_limit", V::RealArray)
                    .no_default()
                    .at_least(1e-6)
                    .sized(ArraySize::by("n_joints"))
                    .broadcasts()
                    .described("largest |change of the commanded qdot| per second (rad/s^2 or "
                               "m/s^2), one value for all joints or one per joint (default: the "
                               "allowed velocity limit reached in 0.1 s, 10/s x limit)"));
    p.push_back(PropertySpec("joint_weight", V::RealArray)
                    .default_to(1.0)
                    .at_least(1e-9)
                    .sized(ArraySize::by("n_joints"))
                    .broadcasts()
                    .described("solver joint weights Wq (one value for all, or one per joint)"));
    p.push_back(PropertySpec("joint_weights", V::RealMap)
                    .no_default()
                    .at_least(1e-9)
                    .described("solver joint weights by joint name (override joint_weight)"));
  }
  return p;
}

// The feature-space and joint-space controllers share gains and weights.
std::vector<PropertySpec> pff_properties(bool joint) {
  std::vector<PropertySpec> p;
  p.push_back(PropertySpec("Kp", V::RealArray)
                  .default_to(1.0)
                  .at_least(0.0)
                  .sized(ArraySize::by("n_outputs"))
                  .broadcasts()
                  .described("proportional gain per output (1/s)"));
  if (joint) {
    p.push_back(PropertySpec("Kd", V::RealArray)
                    .default_to(0.0)
                    .at_least(0.0)
                    .sized(ArraySize::by("n_outputs"))
                    .broadcasts()
                    .described("gain on the joint velocity error (feed-forward minus measured)"));
  }
  p.push_back(PropertySpec("W", V::RealArray)
                  .default_to(1.0)
                  .at_least(0.0)
                  .sized(ArraySize::by("n_outputs"))
                  .broadcasts()
                  .described("weight per output, multiplied by the TaskSetting's weight"));
  if (joint) {
    p.push_back(PropertySpec("tolerance", V::Real)
                    .default_to(0.01)
                    .at_least(0.0)
                    .described("largest joint error (rad or m) for e_<task>_converged"));
  } else {
    p.push_back(PropertySpec("position_tolerance", V::Real)
                    .default_to(0.001)
                    .at_least(0.0)
                    .described("o2-to-setpoint distance (m) for e_<task>_converged"));
    p.push_back(PropertySpec("orientation_tolerance", V::Real)
                    .default_to(0.01)
                    .at_least(0.0)
                    .described("o2-to-setpoint rotation angle (rad) for e_<task>_converged"));
  }
  return p;
}

std::vector<double> copy(std::span<const double> s) { return {s.begin(), s.end()}; }

}  // namespace

std::vector<PropertySpec> driver_properties(std::vector<PropertySpec> own) {
  std::vector<PropertySpec> p;
  p.push_back(PropertySpec(std::string(kDriverTypeProperty), V::Text)
                  .no_default()
                  .described("the driver type (in a driver file)"));
  p.push_back(PropertySpec(std::string(kDriverRobotProperty), V::Text)
                  .no_default()
                  .described("the robot it drives (must be the Driver entity's)"));
  p.push_back(PropertySpec(std::string(kDriverPeriodProperty), V::Real)
                  .no_default()
                  .at_least(1e-6)
                  .described("control period (s) when `itasc run` is not given --period"));
  for (PropertySpec& s : own) p.push_back(std::move(s));
  return p;
}

namespace {

// A robot or object type with the URDF it ships and its other names.
ComponentType shipped(ComponentType t, std::string urdf, std::vector<std::string> aliases) {
  t.urdf = std::move(urdf);
  t.aliases = std::move(aliases);
  return t;
}

// Filled by RegisterBuiltin objects during static initialisation (a function-local static, so
// that it exists whichever translation unit's initialiser runs first).
std::vector<ComponentType (*)()>& registered() {
  static std::vector<ComponentType (*)()> v;
  return v;
}

// The built-in registry once builtin_registry() has made it, else nullptr. Another static
// initialiser may ask for the registry (a command's usage text lists the shipped robots) before a
// driver library's RegisterBuiltin has run; that registration must still join it.
Registry*& built() {
  static Registry* r = nullptr;
  return r;
}

Registry make_builtin() {
  Registry r;

  // Robots and objects: kinematics from the URDF they ship (robots/, installed to
  // share/itasc/robots). The paper spells the namespace iTaSC:: and itasc:: both; the short name
  // is the one `itasc robot NAME` is used with.
  r.add(shipped({"iTaSC::pr2Robot", K::Robot,
                 "Willow Garage PR2: fixed base, torso lift, two 7-DOF arms, head pan/tilt",
                 entity_properties(true)},
                "robots/pr2.urdf", {"itasc::pr2Robot", "pr2"}));
  r.add(shipped({"itasc::youBot", K::Robot,
                 "KUKA youBot: planar base (x, y, yaw) and the 5-DOF arm", entity_properties(true)},
                "robots/youbot.urdf", {"iTaSC::youBot", "youbot"}));
  r.add(shipped(
      {"itasc::panda", K::Robot, "Franka Emika Panda: 7-DOF arm and hand", entity_properties(true)},
      "robots/panda.urdf", {"iTaSC::panda", "panda"}));
  r.add(shipped({"iTaSC::FixedObject", K::Object,
                 "an object without degrees of freedom at a fixed place, one frame: handle",
                 entity_properties(false)},
                "robots/fixed_object.urdf", {"itasc::FixedObject", "fixed_object"}));
  r.add(shipped({"itasc::Cupboard", K::Object,
                 "a cupboard: its upper drawer slides (0..0.45 m; handle, rim), its door swings "
                 "(0..1.75 rad; door_handle)",
                 entity_properties(false)},
                "robots/cupboard.urdf", {"iTaSC::Cupboard", "cupboard"}));
  // (comanip) A free body for two hands: a grasp carries it (`carried` defaults to true).
  {
    std::vector<PropertySpec> p = entity_properties(false);
    for (PropertySpec& s : p) {
      if (s.name == "carried") s.default_to(1.0);
    }
    r.add(shipped(
        {"itasc::Tray", K::Object,
         "a tray 0.30 x 0.50 m carried by two hands: frames tray (its centre), "
         "left_handle and right_handle (on the near edge, 0.188 m either side, raised 0.3 rad)",
         std::move(p)},
        "robots/tray.urdf", {"iTaSC::Tray", "tray"}));
  }

  // Virtual kinematic chains.
  r.add({"iTaSC::VKC_sixDof",
         K::Vkc,
         "six-DOF virtual kinematic chain of 1-DOF primitives between o1 and o2",
         {PropertySpec("chain", V::TextArray)
              .needed()
              .one_of({"TransX", "TransY", "TransZ", "RotX", "RotY", "RotZ"})
              .described("primitives from o1 to o2, one feature coordinate each"),
          PropertySpec("svd_threshold", V::Real)
              .default_to(1e-6)
              .at_least(0.0)
              .described("singular values of J_f below it are not inverted (H = J_f^+)")}});

  // Constraint controllers.
  {
    ComponentType t{"iTaSC::CC_sixDof_pff", K::ConstraintController,
                    "proportional control with velocity feed-forward on the feature coordinates "
                    "(y = chi_f)",
                    pff_properties(false)};
    t.space = OutputSpace::Feature;
    t.tolerance = [](const Config& c) {
      ConvergenceTolerance tol;
      tol.position = c.real("position_tolerance");
      tol.orientation = c.real("orientation_tolerance");
      return tol;
    };
    t.make_controller = [](const Config& c, const DeployContext&) {
      return std::make_unique<ProportionalFeedForward>(copy(c.reals("Kp")), copy(c.reals("W")));
    };
    r.add(std::move(t));
  }
  {
    ComponentType t{"iTaSC::CC_PDFJoints", K::ConstraintController,
                    "PD control with feed-forward on the joints of one robot (y = q)",
                    pff_properties(true)};
    t.space = OutputSpace::Joint;
    t.tolerance = [](const Config& c) {
      ConvergenceTolerance tol;
      tol.joint = c.real("tolerance");
      return tol;
    };
    t.make_controller = [](const Config& c, const DeployContext&) {
      return std::make_unique<ProportionalFeedForward>(copy(c.reals("Kp")), copy(c.reals("W")),
                                                       copy(c.reals("Kd")));
    };
    r.add(std::move(t));
  }
  {
    ComponentType t{"itasc::JointLimitAvoidance",
                    K::ConstraintController,
                    "keeps the joints of one robot away from their limits (y = q, active only "
                    "within `margin` of a limit)",
                    {PropertySpec("margin", V::Real)
                         .default_to(0.1)
                         .at_least(1e-6)
                         .described("width of the band inside each limit where the task acts "
                                    "(rad or m; at most a quarter of the joint's range)"),
                     PropertySpec("Kp", V::Real)
                         .default_to(2.0)
                         .at_least(0.0)
                         .described("gain pushing a joint back out of the band (1/s)")}};
    t.space = OutputSpace::Joint;
    t.make_controller = [](const Config& c, const DeployContext& ctx) {
      return std::make_unique<JointLimitAvoidance>(ctx.lower, ctx.upper, c.real("margin"),
                                                   c.real("Kp"));
    };
    r.add(std::move(t));
  }

  // (comanip) Impedance: a spring and a damper per feature coordinate that yield to the
  // external wrench on o2 (src/runtime/compliance.cpp).
  {
    ComponentType t{"itasc::CC_impedance",
                    K::ConstraintController,
                    "velocity-resolved impedance on the feature coordinates: D (ydot - ydot_ff) "
                    "= K (y_d - y) + J_f^T w, w the external wrench on o2 (a push of F moves a "
                    "coordinate F/K off its setpoint)",
                    {PropertySpec("stiffness", V::RealArray)
                         .needed()
                         .at_least(1e-9)
                         .sized(ArraySize::by("n_outputs"))
                         .broadcasts()
                         .described("K per output (N/m for a translation, N m/rad for a rotation)"),
                     PropertySpec("damping", V::RealArray)
                         .needed()
                         .at_least(1e-9)
                         .sized(ArraySize::by("n_outputs"))
                         .broadcasts()
                         .described("D per output (N s/m, N m s/rad); K/D is the P gain (1/s)")}};
    for (PropertySpec& p : pff_properties(false)) {
      if (p.name != "Kp") t.properties.push_back(std::move(p));
    }
    t.space = OutputSpace::Feature;
    t.takes_wrench = true;
    t.tolerance = [](const Config& c) {
      ConvergenceTolerance tol;
      tol.position = c.real("position_tolerance");
      tol.orientation = c.real("orientation_tolerance");
      return tol;
    };
    t.make_controller = [](const Config& c, const DeployContext&) {
      return std::make_unique<ImpedanceController>(copy(c.reals("stiffness")),
                                                   copy(c.reals("damping")), copy(c.reals("W")));
    };
    r.add(std::move(t));
  }
  // (comanip) Admittance: the feature coordinates move with the external wrench on o2
  // (src/runtime/compliance.cpp).
  {
    ComponentType t{"itasc::CC_admittance",
                    K::ConstraintController,
                    "admittance on the feature coordinates: each moves at gain x (|force| - "
                    "dead_band) in the direction of the external wrench on o2 (J_f^T w), within "
                    "max_vel; still inside the dead band",
                    {PropertySpec("gain", V::RealArray)
                         .needed()
                         .at_least(0.0)
                         .sized(ArraySize::by("n_outputs"))
                         .broadcasts()
                         .described("velocity per unit of force beyond the dead band ((m/s)/N, "
                                    "(rad/s)/(N m)); 0: the coordinate does not yield"),
                     PropertySpec("dead_band", V::RealArray)
                         .default_to(0.0)
                         .at_least(0.0)
                         .sized(ArraySize::by("n_outputs"))
                         .broadcasts()
                         .described("forces up to this are ignored (N, N m)"),
                     PropertySpec("max_vel", V::RealArray)
                         .needed()
                         .at_least(1e-9)
                         .sized(ArraySize::by("n_outputs"))
                         .broadcasts()
                         .described("largest |desired velocity| per output (m/s, rad/s)"),
                     PropertySpec("idle_time", V::Real)
                         .default_to(1.0)
                         .at_least(0.0)
                         .described("e_<task>_converged once pushed and then no output pushed "
                                    "beyond its dead band for this long (s): the person let go")}};
    for (PropertySpec& p : pff_properties(false)) {
      if (p.name == "Kp") {
        p.default_to(0.0).described(
            "gain towards the setpoint added to the admittance (1/s); "
            "0: the coordinate stays where the push left it");
      }
      t.properties.push_back(std::move(p));
    }
    t.space = OutputSpace::Feature;
    t.takes_wrench = true;
    t.tolerance = [](const Config& c) {
      ConvergenceTolerance tol;
      tol.position = c.real("position_tolerance");
      tol.orientation = c.real("orientation_tolerance");
      return tol;
    };
    t.make_controller = [](const Config& c, const DeployContext& ctx) {
      return std::make_unique<AdmittanceController>(
          copy(c.reals("gain")), copy(c.reals("dead_band")), copy(c.reals("max_vel")),
          copy(c.reals("Kp")), copy(c.reals("W")), c.real("idle_time"), ctx.period);
    };
    r.add(std::move(t));
  }

  // Solvers. Their parameters come from the Solver entity's config, like any component's.
  {
    const solver::WdlsOptions d;
    ComponentType t{"iTaSC::WDLSPriorVelSolver",
                    K::Solver,
                    "weighted damped least-squares prioritized velocity solver (the original "
                    "iTaSC's)",
                    {PropertySpec("bound_max", V::Real)
                         .default_to(d.bound_max)
                         .at_least(1e-9)
                         .described("damping starts when the smallest singular value of a level "
                                    "falls below 1/bound_max; larger: less damping, faster near "
                                    "singularities"),
                     PropertySpec("pinv_threshold", V::Real)
                         .default_to(d.pinv_threshold)
                         .at_least(0.0)
                         .described("singular values below it are not projected out of the "
                                    "lower levels")}};
    t.make_solver = [](const Config& c, const solver::ProblemLayout& layout) {
      solver::WdlsOptions o;
      o.bound_max = c.real("bound_max");
      o.pinv_threshold = c.real("pinv_threshold");
      return std::unique_ptr<solver::Solver>(std::make_unique<solver::WdlsSolver>(layout, o));
    };
    r.add(std::move(t));
  }
  {
    const solver::HqpOptions d;
    ComponentType t{
        "itasc::HQPVelSolver",
        K::Solver,
        "hierarchical QP velocity solver with joint position and velocity limits as hard bounds",
        {PropertySpec("damping", V::Real)
             .default_to(d.damping)
             .at_least(0.0)
             .described("regularisation of each level (bounded velocities at singularities)"),
         PropertySpec("feasibility_tolerance", V::Real)
             .default_to(d.feasibility_tolerance)
             .at_least(0.0)
             .described("inequality rows left outside their bounds by more make the level "
                        "infeasible"),
         PropertySpec("rank_threshold", V::Real)
             .default_to(d.rank_threshold)
             .at_least(0.0)
             .described("rows a level fixes count as independent above it"),
         PropertySpec("tolerance", V::Real)
             .default_to(d.tolerance)
             .at_least(0.0)
             .described("primal and dual feasibility of the active set"),
         PropertySpec("max_iterations", V::Count)
             .default_to(d.max_iterations)
             .at_most(1e6)
             .described("active-set iterations per level; 0: 4 (joints + rows) + 20"),
         PropertySpec("warm_start", V::Boolean)
             .default_to(d.warm_start ? 1.0 : 0.0)
             .described("start from the previous cycle's active sets"),
         PropertySpec("joint_limit_margin", V::Real)
             .default_to(kJointLimitMargin)
             .at_least(0.0)
             .described("keep this far inside the joint position limits (rad or m)"),
         PropertySpec("joint_limit_gain", V::Real)
             .default_to(kJointLimitGain)
             .at_least(1e-9)
             .at_most(1.0)
             .described("fraction of the distance to a position limit a joint may cover per "
                        "cycle")}};
    t.make_solver = [](const Config& c, const solver::ProblemLayout& layout) {
      solver::HqpOptions o;
      o.damping = c.real("damping");
      o.feasibility_tolerance = c.real("feasibility_tolerance");
      o.rank_threshold = c.real("rank_threshold");
      o.tolerance = c.real("tolerance");
      o.max_iterations = static_cast<int>(c.integer("max_iterations"));
      o.warm_start = c.boolean("warm_start");
      return std::unique_ptr<solver::Solver>(std::make_unique<solver::HqpSolver>(layout, o));
    };
    t.joint_bounds = [](const Config& c) {
      return JointBoundOptions{c.real("joint_limit_margin"), c.real("joint_limit_gain")};
    };
    r.add(std::move(t));
  }

  // Setpoint generators.
  {
    ComponentType t{
        "trajectory_generators::nAxesGeneratorPos",
        K::SetpointGenerator,
        "n-axes position trajectory: one trapezoidal velocity profile, all axes synchronized",
        {PropertySpec("num_axes", V::Count)
             .no_default()
             .described("number of axes; when given, must equal the task's outputs"),
         PropertySpec("max_vel", V::RealArray)
             .needed()
             .at_least(1e-9)
             .sized(ArraySize::by("n_outputs"))
             .broadcasts()
             .described("velocity limit per axis"),
         PropertySpec("max_acc", V::RealArray)
             .needed()
             .at_least(1e-9)
             .sized(ArraySize::by("n_outputs"))
             .broadcasts()
             .described("acceleration limit per axis"),
         PropertySpec("target", V::RealArray)
             .no_default()
             .sized(ArraySize::by("n_outputs"))
             .described("the goal (absolute, or an offset from the start when `relative`)"),
         PropertySpec("relative", V::Boolean)
             .default_to(0.0)
             .described("the target is an offset from where the task is when started")}};
    t.make_generator = [](const Config& c, const DeployContext&) {
      return std::make_unique<NAxesGeneratorPos>(copy(c.reals("max_vel")), copy(c.reals("max_acc")),
                                                 copy(c.reals("target")), c.boolean("relative"));
    };
    r.add(std::move(t));
  }
  {
    ComponentType t{"trajectory_generators::SimpleGenerator6D",
                    K::SetpointGenerator,
                    "a constant setpoint for the task's outputs",
                    {PropertySpec("num_outputs", V::Count)
                         .no_default()
                         .described("number of outputs; when given, must equal the task's"),
                     PropertySpec("setpoint", V::RealArray)
                         .needed()
                         .sized(ArraySize::by("n_outputs"))
                         .described("the desired outputs")}};
    t.make_generator = [](const Config& c, const DeployContext&) {
      return std::make_unique<SimpleGenerator>(copy(c.reals("setpoint")));
    };
    r.add(std::move(t));
  }

  // Drivers.
  {
    ComponentType t{
        std::string(SimulationDriver::kType), K::Driver,
        "built-in kinematic simulation: integrates the joint velocities within the joint "
        "limits, closes a gripper on e_grasp (a held drawer follows it)",
        driver_properties({PropertySpec("initial_positions", V::RealMap)
                               .no_default()
                               .described("initial joint positions by joint name"),
                           PropertySpec("grasp_distance", V::Real)
                               .default_to(0.01)
                               .at_least(0.0)
                               .described("e_grasp attaches a gripper to a handle closer than "
                                          "this (m)"),
                           // (comanip) The scripted person (driver.hpp, Options).
                           PropertySpec("wrench_frame", V::Text)
                               .no_default()
                               .described("the frame the scripted person pushes: o2 of a task "
                                          "whose controller takes a wrench (\"pr2.r_gripper_tool_"
                                          "frame\")"),
                           PropertySpec("wrench_profile", V::RealArray)
                               .no_default()
                               .described("pushes, 8 numbers each: start and end (s), fx fy fz "
                                          "(N), mx my mz (N m), world coordinates"),
                           PropertySpec("wrench_ramp", V::Real)
                               .default_to(0.2)
                               .at_least(0.0)
                               .described("each push rises and falls smoothly over this (s)"),
                           PropertySpec("wrench_start_event", V::Text)
                               .no_default()
                               .described("the profile's times count from this event (default: "
                                          "from the start of the run)")})};
    t.make_driver = &SimulationDriver::make;
    t.check_driver = &SimulationDriver::check;
    t.driver_events = {"e_grasp", "e_release", "e_grasped", "e_grasp_failed", "e_released"};
    r.add(std::move(t));
  }
  // The tracing application's types (issue 14): a controller of some feature coordinates, the
  // Lissajous and Cartesian setpoint generators (their own source files).
  r.add(partial_pff_type());
  r.add(lissajous_type());
  r.add(cartesian_generator_type());

  for (ComponentType (*make)() : registered()) r.add(make());
  return r;
}

}  // namespace

RegisterBuiltin::RegisterBuiltin(ComponentType (*make)()) {
  registered().push_back(make);
  if (built() != nullptr) built()->add(make());
}

const Registry& builtin_registry() {
  static Registry r = make_builtin();
  built() = &r;
  return r;
}

}  // namespace itasc::runtime
