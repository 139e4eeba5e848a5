// itasc::load: the one list of checks every caller makes (include/itasc/load.hpp).
#include "itasc/load.hpp"

#include "itasc/fsm/model_check.hpp"
#include "itasc/kinematics/verify.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc {

std::vector<model::VerificationPass> verification_passes(const CheckOptions& options) {
  std::vector<model::VerificationPass> passes = {{"kinematics", kinematics::verify_model},
                                                 fsm::verification_pass()};
  if (options.deployment_checks) {
    const runtime::Registry* registry = options.registry;
    passes.push_back({"deployment", [registry](const model::Model& m, Diagnostics& diags) {
                        // `itasc run` never deploys a model with errors: neither does the check.
                        if (diags.has_errors()) return;
                        runtime::DeployOptions o;
                        o.registry = registry;
                        o.load_statecharts = false;  // the fsm pass checked them
                        (void)runtime::Engine::deploy(m, o, diags);
                      }});
  }
  passes.insert(passes.end(), options.extra_passes.begin(), options.extra_passes.end());
  return passes;
}

std::optional<model::Model> load(const std::string& path, const CheckOptions& options,
                                 Diagnostics& diags) {
  const runtime::Registry& registry =
      options.registry != nullptr ? *options.registry : runtime::builtin_registry();
  // The verifier resolves type names against the registry's own view of its entries.
  const model::Catalog catalog = registry.catalog();
  model::LoadAndCheckOptions lo;
  lo.dsl = options.dsl;
  lo.catalog = &catalog;
  lo.passes = verification_passes(options);
  return model::load_and_check(path, lo, diags);
}

}  // namespace itasc
