// `itasc check` verifies the statecharts a model references (FSM{fsm = "file://..."} of the
// application, the iTaSC level and every task), as one more pass on the compiled Model.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "itasc/core/diagnostic.hpp"
#include "itasc/fsm/host.hpp"
#include "itasc/model/model.hpp"

namespace itasc::fsm {

// Loads and checks each file (once, even when referenced twice) in one sandbox. The levels talk
// by events, so an event one file raises counts as raised for all of them.
void check_files(std::span<const std::string> paths, Diagnostics& diags);

// A chart as the runtime attaches it to the event bus: its file, its level and the name
// itasc.raise targets it by ("application", "itasc", or the task's name).
struct ChartFile {
  std::string file;
  ChartLevel level = ChartLevel::Task;
  std::string name;
};

// check_files on the charts' files, and every itasc.raise(event, 'target') with a literal target
// checked against the charts there are: an unknown target is an error at the line of the call,
// as it would be at run time.
void check_charts(std::span<const ChartFile> charts, Diagnostics& diags);

// The functions the engine gives the statecharts as itasc.<name> (without the prefix).
std::span<const std::string_view> engine_chart_functions() noexcept;

// check_charts on every FSM file of the model.
void check_model_fsms(const model::Model& m, Diagnostics& diags);

// {"fsm", check_model_fsms}, for model::LoadOptions::passes.
model::VerificationPass verification_pass();

}  // namespace itasc::fsm
