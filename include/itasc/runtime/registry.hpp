// The component registry: every type a model may name (`iTaSC::CC_sixDof_pff`, ...) with its
// kind, its other names, its properties, the URDF a robot or object type ships and the factory
// that deploys it. One entry per type, in one place (src/runtime/registry.cpp); the verifier's
// model::Catalog is made from it (catalog()), so `itasc check`, `itasc run` and `itasc robot`
// accept exactly the same names.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/model/catalog.hpp"
#include "itasc/runtime/components.hpp"
#include "itasc/runtime/io.hpp"
#include "itasc/runtime/properties.hpp"

namespace itasc::solver {
class Solver;
class ProblemLayout;
}  // namespace itasc::solver
namespace itasc::kinematics {
class Vkc;
}

namespace itasc::runtime {

// What a factory gets besides the checked properties.
struct DeployContext {
  std::string name;            // the entity's name (task, generator, ...)
  std::string path;            // its model path
  int outputs = 0;             // outputs of the task it belongs to / feeds
  double period = 0.001;       // (comanip) s, the control period (controllers that time things)
  std::vector<double> lower;   // joint-space tasks: the robot's joint limits
  std::vector<double> upper;
  std::vector<double> velocity;
  // (tracing, added) Feature-space tasks: the VKC whose feature coordinates are the outputs, and
  // their names in chain order ("TransX", ...); nullptr and empty for joint-space tasks.
  const kinematics::Vkc* vkc = nullptr;
  std::vector<std::string> coordinates;
  SourceRegion where;  // (tracing, added) where the model writes the component
  // (tracing, added) Where a factory reports what the property checks cannot see (a name not in
  // the chain, frequencies without a common period); it then returns nullptr. Set by deploy().
  Diagnostics* diags = nullptr;
};

// How a constraint controller relates outputs to the robot (docs/design.md, Loop closure and
// task rows).
enum class OutputSpace : std::uint8_t {
  Feature,  // y = chi_f of the task's VKC (C_f = I, C_q = 0): needs a VKC and o1/o2
  Joint,    // y = q of the TaskSetting's robot (C_q = I): no VKC, needs `robot`
};

// How the q̇ bounds follow from the joint position limits (solver::JointLimits).
struct JointBoundOptions {
  double margin = 0.01;  // keep this far inside the limits (rad or m)
  double gain = 0.5;     // fraction of the distance to a limit a joint may cover per cycle
};

struct ComponentType {
  ComponentType() = default;
  ComponentType(std::string n, model::ComponentKind k, std::string d,
                std::vector<PropertySpec> p = {})
      : name(std::move(n)), kind(k), description(std::move(d)), properties(std::move(p)) {}

  std::string name;  // the key models use
  model::ComponentKind kind = model::ComponentKind::ConstraintController;
  std::string description;
  std::vector<PropertySpec> properties;
  // Other names of the same type (the paper writes both iTaSC:: and itasc::; a shipped robot's
  // short name, `itasc robot pr2`). find() resolves them; models compile to `name`.
  std::vector<std::string> aliases;
  // Robots and objects: the URDF the type ships, relative to itasc::data_dir()
  // ("robots/pr2.urdf"); empty when a model must give its own (config property `urdf`).
  std::string urdf;
  OutputSpace space = OutputSpace::Feature;  // constraint controllers only
  // (comanip, added) Feature-space constraint controllers that yield to an external wrench on o2
  // (CcInput::force): the engine asks the driver for the wrench on that frame
  // (DriverContext::wrench_frames).
  bool takes_wrench = false;

  // Exactly the one matching `kind` is set (robots, objects and VKCs are built by the engine
  // from their URDF and chain; their entries carry properties only).
  std::function<std::unique_ptr<SetpointGenerator>(const Config&, const DeployContext&)>
      make_generator;
  std::function<std::unique_ptr<ConstraintController>(const Config&, const DeployContext&)>
      make_controller;
  std::function<std::unique_ptr<solver::Solver>(const Config&, const solver::ProblemLayout&)>
      make_solver;
  DriverFactory make_driver;
  // Drivers: the checks of its properties against the scene (joint names, ...) that deploy()
  // makes, so that `itasc check` reports them without opening the driver. Optional.
  std::function<void(const Config&, const DriverContext&, Diagnostics&)> check_driver;
  // Drivers: the events it handles and raises (e_grasp, e_grasped, ...), known to every
  // statechart from deploy on.
  std::vector<std::string> driver_events;
  // Constraint controllers: when the task counts as converged (e_<task>_converged), from its
  // properties. Unset: the defaults of ConvergenceTolerance.
  std::function<ConvergenceTolerance(const Config&)> tolerance;
  // Solvers that take the joint position and velocity limits as hard bounds each cycle (the
  // engine fills Problem::qdot_min/qdot_max): how, from the solver's properties. Unset: none.
  std::function<JointBoundOptions(const Config&)> joint_bounds;
};

class Registry {
 public:
  // Adds a type; a second entry of the same name replaces the first (setup only).
  void add(ComponentType t);
  // The entry whose name or one of whose aliases is `name`; nullptr when none.
  const ComponentType* find(std::string_view name) const;
  std::span<const ComponentType> types() const { return types_; }
  std::vector<std::string> names(model::ComponentKind kind) const;

  // The verifier's view of the same types (name, kind, description, aliases, shipped URDF).
  model::Catalog catalog() const;

 private:
  std::vector<ComponentType> types_;
};

// The q̇ bounds from the joint position limits (solver::JointLimits) a solver with hard bounds
// gets unless its config says otherwise (`joint_limit_margin`, `joint_limit_gain`).
inline constexpr double kJointLimitMargin = 0.01;
inline constexpr double kJointLimitGain = 0.5;

// The properties every driver type has, which the engine reads (a driver file's `type`, the
// `robot` it drives, its control `period`), followed by the type's own.
inline constexpr std::string_view kDriverTypeProperty = "type";
inline constexpr std::string_view kDriverRobotProperty = "robot";
inline constexpr std::string_view kDriverPeriodProperty = "period";
std::vector<PropertySpec> driver_properties(std::vector<PropertySpec> own = {});

// The built-in types: the paper's and ours, and those of the libraries above the runtime that
// registered with RegisterBuiltin.
const Registry& builtin_registry();

// Types defined in libraries above the runtime (drivers such as itasc::MujocoDriver, which need
// the engine's contract but which the runtime cannot depend on) join the built-in ones: such a
// library holds one static RegisterBuiltin, which adds its type before main() runs, and is
// linked whole (CMake: $<LINK_LIBRARY:WHOLE_ARCHIVE,lib>) into the programs that offer it. The
// order of static initialisers does not matter: a registration after the first
// builtin_registry() call joins the registry made then (pointers from an earlier find() stay
// valid only until then, so register during static initialisation, not in main()).
class RegisterBuiltin {
 public:
  explicit RegisterBuiltin(ComponentType (*make)());
};

}  // namespace itasc::runtime
