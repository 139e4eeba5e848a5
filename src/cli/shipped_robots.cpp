#include "shipped_robots.hpp"

#include "itasc/core/source.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::cli {

namespace {
bool is_entity(model::ComponentKind k) {
  return k == model::ComponentKind::Robot || k == model::ComponentKind::Object;
}
}  // namespace

std::vector<ShippedRobot> shipped_robots() {
  std::vector<ShippedRobot> out;
  for (const model::ComponentKind kind :
       {model::ComponentKind::Robot, model::ComponentKind::Object}) {
    for (const runtime::ComponentType& t : runtime::builtin_registry().types()) {
      if (t.kind == kind && !t.urdf.empty()) out.push_back({t.name, t.aliases, t.description});
    }
  }
  return out;
}

std::vector<std::string> shipped_robot_names() {
  std::vector<std::string> out;
  for (const ShippedRobot& r : shipped_robots()) {
    out.push_back(r.name);
    out.insert(out.end(), r.aliases.begin(), r.aliases.end());
  }
  return out;
}

std::optional<RobotArgument> resolve_robot_argument(std::string_view arg) {
  if (arg.empty()) return std::nullopt;
  const runtime::ComponentType* t = runtime::builtin_registry().find(arg);
  if (t != nullptr && is_entity(t->kind)) {
    if (t->urdf.empty()) return std::nullopt;
    return RobotArgument{data_dir() + "/" + t->urdf, t->kind == model::ComponentKind::Robot};
  }
  if (auto uri = resolve_file_uri(arg, "")) return RobotArgument{*uri, true};
  return RobotArgument{std::string(arg), true};
}

}  // namespace itasc::cli
