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
  for (const ComponentType& t : types) {
    for (const std::string& a : t.aliases) {
      if (a == name) return &t;
    }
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

}  // namespace itasc::model
