// Verification of a compiled model against the robots' and objects' URDFs (a pass of
// `itasc check`): every entity has a kinematic model that loads, every o1/o2 frame exists in it,
// every VKC chain spans the 6-D relative motion.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "itasc/core/diagnostic.hpp"

namespace itasc::model {
struct Model;
enum class EntityKind : std::uint8_t;
}  // namespace itasc::model

namespace itasc::kinematics {

struct EntityUrdf {
  std::string path;  // the URDF file
  bool controlled;   // a Robot (true) or an Object (false)
};

// The URDF of robot or object `index`: the `urdf` property of its config (a file:// URI, inline
// `{urdf = "file://..."}` or a .cpf `<simple name="urdf">`), else the shipped URDF of its type.
// nullopt with a diagnostic at the entity when there is none.
std::optional<EntityUrdf> entity_urdf(const model::Model& m, model::EntityKind kind,
                                      std::size_t index, Diagnostics& diags);

// The checks above, diagnostics in the paper's form:
//   err@ app: failed to resolve TaskSetting.o1: upper_drawer.handel   (help: did you mean ...)
//   err@ app.itasc.tasks[1].vkc.config[2].chain: chain spans only a 5-D relative motion ...
void verify_model(const model::Model& m, Diagnostics& diags);

}  // namespace itasc::kinematics
