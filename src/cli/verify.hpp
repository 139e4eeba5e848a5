// What `itasc check` and `itasc run` verify before anything runs, in one place so that both
// commands report the same diagnostics for the same model.
#pragma once

#include "itasc/fsm/model_check.hpp"
#include "itasc/kinematics/verify.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"

namespace itasc::cli {

// The component types both commands accept: the runtime registry's.
inline const model::Catalog& registry_catalog() {
  static const model::Catalog catalog = runtime::runtime_catalog();
  return catalog;
}

// The verifications of later layers on the compiled Model (kinematics: frames exist in the
// URDFs, VKC chains span 6-D; fsm: statechart files are valid). `itasc check` adds the
// deployment pass (runtime::deployment_pass); `itasc run` deploys for real instead, which makes
// the same checks with the same messages. Add yours here, in order.
inline std::vector<model::VerificationPass> verification_passes() {
  return {{"kinematics", kinematics::verify_model}, fsm::verification_pass()};
}

}  // namespace itasc::cli
