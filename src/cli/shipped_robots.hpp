// The robots and objects the registry ships URDFs for, as `itasc robot NAME` and
// `itasc sim-node NAME` take them: by exactly the names and aliases `itasc check` accepts in a
// model's Robot or Object type (runtime::builtin_registry(), the one list).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace itasc::cli {

struct ShippedRobot {
  std::string name;                  // the component type, e.g. "iTaSC::pr2Robot"
  std::vector<std::string> aliases;  // its other names, e.g. "itasc::pr2Robot", "pr2"
  std::string description;
};

struct RobotArgument {
  std::string urdf;        // path of the URDF to load
  bool controlled = true;  // false for an Object type (its joints are not commanded)
};

// The shipped robot and object types, robots first.
std::vector<ShippedRobot> shipped_robots();

// Every name a shipped robot or object goes by (its type's name and aliases), for did-you-mean.
std::vector<std::string> shipped_robot_names();

// `arg` as a registered robot or object type (name or alias) shipping a URDF, else a file:// URI
// or a path to a URDF file. nullopt for a registered type without a URDF, or an empty argument.
std::optional<RobotArgument> resolve_robot_argument(std::string_view arg);

}  // namespace itasc::cli
