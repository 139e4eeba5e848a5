#include <ostream>

#include "command.hpp"
#include "itasc/core/source.hpp"

namespace itasc::cli {
namespace {
int run_version(std::span<const std::string>, std::ostream& out, std::ostream&) {
  out << "itasc 0.1.0 (iTaSC meta-model 0.1)\n"
      << "data: " << data_dir() << "\n";  // robots/ and fsm/ (ITASC_DATA_DIR overrides)
  return kOk;
}
const CommandRegistrar reg{{"version", "print the version", "usage: itasc version\n", run_version}};
}  // namespace
}  // namespace itasc::cli
