// `itasc generate app.lua --target T -o DIR [--force]`: verify the model as `itasc check` does,
// refuse with the diagnostics when there is an error, else write the target's files to DIR.
#include <ostream>
#include <string>

#include "command.hpp"
#include "itasc/codegen/generate.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/load.hpp"
#include "itasc/model/model.hpp"

namespace itasc::cli {
namespace {

constexpr std::string_view kUsageText =
    "usage: itasc generate <app.lua> --target T -o DIR [--force]\n"
    "\n"
    "Verifies the model (every check of `itasc check`; on errors it prints them and writes\n"
    "nothing) and generates the M0 deployment of target T into the new folder DIR.\n"
    "\n"
    "  --target T   dot: Graphviz diagrams of the model and of every statechart\n"
    "               orocos: the original iTaSC's Orocos deployment (.ops, rttlua, .cpf files)\n"
    "               cpp: a standalone C++ program with the model compiled in "
    "(find_package(itasc))\n"
    "               ros: a ROS 1 package: that program as a node with itasc::RosDriver, a\n"
    "               launch file (robot_description, robot_state_publisher, a simulated robot)\n"
    "  -o DIR       the output folder; it must not exist (see --force)\n"
    "  --force      write into DIR even when it exists (files of the same name are replaced)\n"
    "\n"
    "exit status: 0 generated, 1 model errors, 2 usage, unreadable model or unwritable folder\n";

std::string targets_list() {
  std::string s;
  for (std::string_view t : codegen::target_names()) s += (s.empty() ? "" : ", ") + std::string(t);
  return s;
}

int run_generate(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string file, dir, target_text;
  bool force = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--target" || a == "-o") {
      if (i + 1 >= args.size()) {
        err << "itasc generate: " << a << " takes a value\n" << kUsageText;
        return kUsage;
      }
      (a == "-o" ? dir : target_text) = args[++i];
    } else if (a == "--force") {
      force = true;
    } else if (!a.empty() && a[0] == '-') {
      err << "itasc generate: unknown option '" << a << "'\n" << kUsageText;
      return kUsage;
    } else if (file.empty()) {
      file = a;
    } else {
      err << "itasc generate: one model file at a time (got '" << file << "' and '" << a << "')\n";
      return kUsage;
    }
  }
  if (file.empty() || dir.empty() || target_text.empty()) {
    err << "itasc generate: needs a model file, --target and -o\n" << kUsageText;
    return kUsage;
  }
  const std::optional<codegen::Target> target = codegen::parse_target(target_text);
  if (!target) {
    err << "itasc generate: unknown target '" << target_text << "' (targets: " << targets_list()
        << ")\n";
    return kUsage;
  }
  if (!read_file(file)) {
    err << "itasc generate: cannot read model file " << file << '\n';
    return kUsage;
  }

  // The same verification as `itasc check`: a model with errors is not a deployment.
  Diagnostics diags;
  std::optional<model::Model> m = load(file, {}, diags);
  std::optional<codegen::Output> output;
  if (m && !diags.has_errors()) {
    codegen::Options options;
    options.model_label = file;
    output = codegen::generate(*m, *target, options, diags);
  }
  if (!output || diags.has_errors()) {
    render_text(out, diags);
    const std::size_t n = diags.count(Severity::Error);
    out << file << ": " << n << (n == 1 ? " error" : " errors") << "; nothing generated\n";
    return kModelErrors;
  }
  if (!diags.empty()) render_text(out, diags);  // warnings
  if (const auto error = codegen::write_output(*output, dir, force)) {
    err << "itasc generate: " << *error << '\n';
    return kUsage;
  }
  out << "itasc generate: " << file << " -> " << dir << " (" << target_text << ", "
      << output->files.size() << " files)\n";
  for (const codegen::File& f : output->files) out << "  " << f.path << '\n';
  return kOk;
}

const CommandRegistrar reg{{"generate",
                            "generate a deployment (dot, orocos, cpp) from a verified model",
                            kUsageText, run_generate}};

}  // namespace
}  // namespace itasc::cli
