// `itasc check` verifies the statecharts a model references (FSM{fsm = "file://..."} of the
// application, the iTaSC level and every task), as one more pass on the compiled Model.
#pragma once

#include <span>
#include <string>

#include "itasc/core/diagnostic.hpp"
#include "itasc/model/model.hpp"

namespace itasc::fsm {

// Loads and checks each file (once, even when referenced twice) in one sandbox. The levels talk
// by events, so an event one file raises counts as raised for all of them.
void check_files(std::span<const std::string> paths, Diagnostics& diags);

// check_files on every FSM file of the model.
void check_model_fsms(const model::Model& m, Diagnostics& diags);

// {"fsm", check_model_fsms}, for model::LoadOptions::passes.
model::VerificationPass verification_pass();

}  // namespace itasc::fsm
