// What the editor can tell about the language: each constructor's fields (from the metamodel
// itself, so they are never out of step with `itasc check`), what each field means, the
// component types and their properties (from the registry), the VKC primitives.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace itasc::runtime {
struct ComponentType;
struct PropertySpec;
}  // namespace itasc::runtime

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
// One property of a type: its value type, default ("required", "none" when it has neither), its
// range or choices, and what it means.
std::string describe_property(const runtime::ComponentType& t, const runtime::PropertySpec& p);
std::string default_text(const runtime::PropertySpec& p);
// "double, default 0.001, 0 .. inf": the value type, default and range in one line.
std::string property_summary(const runtime::PropertySpec& p);
// The .cpf element that writes `p` with its default (Orocos XML), for completion.
std::string cpf_element(const runtime::PropertySpec& p);

const std::vector<std::string>& chain_primitives();

}  // namespace itasc::lsp
