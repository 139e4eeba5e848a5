// The component types a model may name in its `type` fields ("iTaSC::CC_sixDof_pff"). One plain
// registry: the verifier resolves types against it, and later layers attach what they need to
// the same entries (implementations, property specs) so that a type exists in exactly one place.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::model {

enum class ComponentKind : std::uint8_t {
  Robot,
  Object,
  Vkc,
  ConstraintController,
  Solver,
  SetpointGenerator,
  Driver,
};

// The constructor that declares a component of this kind in a model: "Robot", "VKC", "CC", ...
std::string_view constructor_of(ComponentKind k);

struct ComponentType {
  std::string name;  // registry key, e.g. "iTaSC::VKC_sixDof"
  ComponentKind kind;
  std::string description;  // one line, for `itasc` listings and help texts
};

struct Catalog {
  std::vector<ComponentType> types;

  const ComponentType* find(std::string_view name) const;
  std::vector<std::string> names(ComponentKind kind) const;
  std::vector<std::string> all_names() const;
  // Adds or replaces the entry of that name.
  void add(ComponentType t);
};

// The paper's types and ours.
const Catalog& builtin_catalog();

}  // namespace itasc::model
