// Loading a model with every check `itasc check` makes, in one call: the sandboxed Lua, the
// metamodel and its references, the URDF frames and VKC chains, the statecharts, and every
// component's type and properties as deployment would read them.
//
//   itasc::Diagnostics diags;
//   std::optional<itasc::model::Model> app = itasc::load("app.lua", {}, diags);
//   itasc::render_text(std::cerr, diags);     // file:line: err@ path: message, quoted, help
//   if (!app) return 1;                        // an error: nothing is returned
//
// `itasc check`, `itasc run` and `itasc generate` call this; a program embedding the engine gets
// exactly their diagnostics for the same model.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/loader.hpp"
#include "itasc/model/model.hpp"

namespace itasc {

namespace runtime {
class Registry;
}

struct CheckOptions {
  // The component types the model may name, with their properties and factories. nullptr: the
  // built-in ones (runtime::builtin_registry()); a program's own registry (a custom constraint
  // controller added to a copy of the built-in one) is checked by exactly the same passes.
  const runtime::Registry* registry = nullptr;
  // Lua sandbox budget for the model files (instructions, memory) and extra include roots.
  dsl::LoadOptions dsl;
  // Deploy every component once, without statecharts, to check its properties (.cpf files and
  // inline tables) as deployment reads them. `itasc run` turns this off because it deploys for
  // real right after, which makes the same checks with the same messages.
  bool deployment_checks = true;
  // A program's own checks on the compiled Model, run after the built-in ones.
  std::vector<model::VerificationPass> extra_passes;
};

// The model when it has no error (warnings allowed); nullopt otherwise. Every diagnostic found
// is added to `diags`, in the order `itasc check` prints them.
[[nodiscard]] std::optional<model::Model> load(const std::string& path, const CheckOptions& options,
                                 Diagnostics& diags);

// The verifications load() runs after the model compiles, in order: kinematics, statecharts,
// then (with options.deployment_checks) deployment, then options.extra_passes.
std::vector<model::VerificationPass> verification_passes(const CheckOptions& options);

}  // namespace itasc
