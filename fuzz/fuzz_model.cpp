// libFuzzer target: the model loader and every check `itasc check` makes (metamodel, references,
// URDF frames, statecharts, deployment of every component), then both renderings of the
// diagnostics. Input: a multi-file model (fuzz_files.hpp). A crash, a sanitizer report, an
// exception or a hang (libFuzzer -timeout) is a finding.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_files.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/load.hpp"
#include "itasc/model/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace itasc;
  fuzz::clear_scratch();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::string app;
  for (const auto& [name, text] : fuzz::split_files(in)) {
    const std::string p = fuzz::write_scratch(name, text);
    if (app.empty()) app = p;
  }
  CheckOptions options;  // every check `itasc check` makes (itasc::load)
  // A tenth of `itasc check`'s instruction budget keeps an endless loop at ~10 ms; the memory
  // limit stays the real one.
  options.dsl.limits.max_instructions = 1'000'000;
  Diagnostics diags;
  (void)load(app, options, diags);
  std::ostringstream sink;
  render_text(sink, diags);
  render_json(sink, diags);
  return 0;
}
