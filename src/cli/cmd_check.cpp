// `itasc check app.lua`: load, verify and compile a model; print every diagnostic.
#include <charconv>
#include <ostream>

#include "command.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/load.hpp"

namespace itasc::cli {
namespace {

constexpr std::string_view kUsageText =
    "usage: itasc check <app.lua> [--format text|json] [--max-instructions N] [--max-memory MB]\n"
    "\n"
    "Loads the model in the sandbox, verifies it against the iTaSC metamodel and its references,\n"
    "then makes the checks `itasc run` makes before it executes (URDF frames, statecharts, every\n"
    "component's type and properties from .cpf files and inline config), and prints every\n"
    "diagnostic (text: file:line, the source line, help; json: one document).\n"
    "The text form ends with a summary line \"N errors, M warnings\"; everything goes to stdout.\n"
    "\n"
    "  --format text|json      output form (default text)\n"
    "  --max-instructions N    Lua instruction budget of the model (default 10000000)\n"
    "  --max-memory MB         Lua memory limit in MiB (default 16)\n"
    "\n"
    "exit status: 0 no error (warnings allowed), 1 model errors, 2 usage or unreadable file\n";

bool parse_count(const std::string& s, std::uint64_t& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end && out > 0;
}

std::string plural(std::size_t n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

int run_check(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string file;
  bool json = false;
  CheckOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& v) {
      if (i + 1 >= args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (a == "--format") {
      if (!value(v) || (v != "text" && v != "json")) {
        err << "itasc check: --format takes text or json\n" << kUsageText;
        return kUsage;
      }
      json = v == "json";
    } else if (a == "--max-instructions") {
      std::uint64_t n = 0;
      if (!value(v) || !parse_count(v, n)) {
        err << "itasc check: --max-instructions takes a positive whole number\n" << kUsageText;
        return kUsage;
      }
      options.dsl.limits.max_instructions = n;
    } else if (a == "--max-memory") {
      std::uint64_t n = 0;
      if (!value(v) || !parse_count(v, n) || n > (1u << 20)) {
        err << "itasc check: --max-memory takes a size in MiB (1 to 1048576)\n" << kUsageText;
        return kUsage;
      }
      options.dsl.limits.max_memory_bytes = static_cast<std::size_t>(n) << 20;
    } else if (!a.empty() && a[0] == '-') {
      err << "itasc check: unknown option '" << a << "'\n" << kUsageText;
      return kUsage;
    } else if (file.empty()) {
      file = a;
    } else {
      err << "itasc check: one model file at a time (got '" << file << "' and '" << a << "')\n";
      return kUsage;
    }
  }
  if (file.empty()) {
    err << kUsageText;
    return kUsage;
  }

  Diagnostics diags;
  int status = kOk;
  if (!read_file(file)) {
    diags.error("", "cannot read model file " + file);
    status = kUsage;
  } else {
    (void)load(file, options, diags);  // every diagnostic is in diags
    status = diags.has_errors() ? kModelErrors : kOk;
  }
  if (json) {
    render_json(out, diags);
  } else {
    render_text(out, diags);
    out << terminal_escape(file) << ": " << plural(diags.count(Severity::Error), "error") << ", "
        << plural(diags.count(Severity::Warning), "warning") << '\n';
  }
  return status;
}

const CommandRegistrar reg{
    {"check", "verify a model and print every diagnostic", kUsageText, run_check}};

}  // namespace
}  // namespace itasc::cli
