// What the editor can tell about the language: each constructor's fields (from the metamodel
// itself, so they are never out of step with `itasc check`), what each field means, the
// component types and their properties (from the registry), the VKC primitives.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace itasc::runtime {
struct ComponentType;
}

namespace itasc::lsp {

struct FieldInfo {
  std::string name;
  std::string expected;  // "a string", "Task{...}", "a number"
  bool optional = false;
  std::string meaning;  // one sentence
};

struct ConstructorInfo {
  std::string name;
  std::vector<FieldInfo> fields;  // in the metamodel's order
};

// Every constructor the metamodel knows, by name (Application, iTASC, Task, ...).
const std::map<std::string, ConstructorInfo>& constructors();

// The constructor a field of `ctor` takes as its value, "" when it takes none (Task.vkc: VKC).
std::string field_constructor(const std::string& ctor, const std::string& field);

// The component kind a constructor's `type` names ("CC" -> ConstraintController types).
std::vector<const runtime::ComponentType*> component_types_for(const std::string& ctor);
const runtime::ComponentType* component_type(const std::string& name);

// Markdown for hover: a component type with its properties, defaults and ranges.
std::string describe_type(const runtime::ComponentType& t);

const std::vector<std::string>& chain_primitives();

}  // namespace itasc::lsp
