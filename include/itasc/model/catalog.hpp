// The component types a model may name in its `type` fields ("iTaSC::CC_sixDof_pff"), as the
// verifier sees them. Not a list of its own: runtime::Registry::catalog() makes it from the
// component registry, where every type is registered once (src/runtime/registry.cpp);
// itasc::load() passes it on.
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
  std::vector<std::string> aliases{};  // other names resolving to this type ("itasc::pr2Robot", "pr2")
  std::string urdf{};  // robots and objects: the shipped URDF, relative to itasc::data_dir(); or ""
};

struct Catalog {
  std::vector<ComponentType> types;

  // By name or alias; nullptr when unknown.
  const ComponentType* find(std::string_view name) const;
  // The names (not the aliases) of one kind, and of all kinds: what did-you-mean suggests.
  std::vector<std::string> names(ComponentKind kind) const;
  std::vector<std::string> all_names() const;
  // Adds or replaces the entry of that name.
  void add(ComponentType t);
};


}  // namespace itasc::model
