#include "itasc/model/catalog.hpp"

namespace itasc::model {

std::string_view constructor_of(ComponentKind k) {
  switch (k) {
    case ComponentKind::Robot: return "Robot";
    case ComponentKind::Object: return "Object";
    case ComponentKind::Vkc: return "VKC";
    case ComponentKind::ConstraintController: return "CC";
    case ComponentKind::Solver: return "Solver";
    case ComponentKind::SetpointGenerator: return "SetpointGenerator";
    case ComponentKind::Driver: return "Driver";
  }
  return "?";
}

const ComponentType* Catalog::find(std::string_view name) const {
  for (const ComponentType& t : types) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<std::string> Catalog::names(ComponentKind kind) const {
  std::vector<std::string> out;
  for (const ComponentType& t : types) {
    if (t.kind == kind) out.push_back(t.name);
  }
  return out;
}

std::vector<std::string> Catalog::all_names() const {
  std::vector<std::string> out;
  for (const ComponentType& t : types) out.push_back(t.name);
  return out;
}

void Catalog::add(ComponentType t) {
  for (ComponentType& e : types) {
    if (e.name == t.name) {
      e = std::move(t);
      return;
    }
  }
  types.push_back(std::move(t));
}

const Catalog& builtin_catalog() {
  using K = ComponentKind;
  static const Catalog catalog{{
      // The paper's (the original iTaSC software's names).
      {"iTaSC::pr2Robot", K::Robot, "Willow Garage PR2, kinematics from robots/pr2"},
      {"iTaSC::FixedObject", K::Object, "an object without degrees of freedom at a fixed place"},
      {"iTaSC::VKC_sixDof", K::Vkc,
       "six-DOF virtual kinematic chain of 1-DOF primitives between o1 and o2"},
      {"iTaSC::CC_sixDof_pff", K::ConstraintController,
       "proportional control with velocity feed-forward on six feature coordinates"},
      {"iTaSC::CC_PDFJoints", K::ConstraintController,
       "PD control with feed-forward on the joints of one robot"},
      {"iTaSC::WDLSPriorVelSolver", K::Solver,
       "weighted damped least-squares prioritized velocity solver"},
      {"trajectory_generators::nAxesGeneratorPos", K::SetpointGenerator,
       "n-axes position trajectory with velocity and acceleration limits"},
      {"trajectory_generators::SimpleGenerator6D", K::SetpointGenerator,
       "constant setpoint for up to six outputs"},
      // Ours.
      {"itasc::HQPVelSolver", K::Solver,
       "hierarchical QP velocity solver with joint position and velocity limits"},
      {"itasc::JointLimitAvoidance", K::ConstraintController,
       "keeps the joints of one robot away from their limits"},
      {"itasc::youBot", K::Robot, "KUKA youBot, kinematics from robots/youbot"},
      {"itasc::panda", K::Robot, "Franka Emika Panda arm"},
      {"itasc::Cupboard", K::Object, "a cupboard whose drawers slide"},
      {"itasc::SimulationDriver", K::Driver, "built-in kinematic simulation of the robots"},
  }};
  return catalog;
}

}  // namespace itasc::model
