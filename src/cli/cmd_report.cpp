// `itasc report LOG.jsonl -o run.html`: the browser report of a run from its log.
#include <iostream>
#include <ostream>

#include "command.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/report/report.hpp"

namespace itasc::cli {
namespace {

constexpr std::string_view kUsageText =
    "usage: itasc report <LOG.jsonl> -o <run.html>\n"
    "\n"
    "Makes one self-contained HTML file from a log of `itasc run --log FILE.jsonl` (or use\n"
    "`itasc run --report run.html` directly): the scene replayed in 3D with a timeline, the\n"
    "task errors, joint positions and velocities against their limits, solver residuals and\n"
    "clamps on the same time axis, and the statecharts over time. It opens offline in any browser.\n"
    "\n"
    "  -o, --output FILE    the HTML file to write\n"
    "\n"
    "exit status: 0 written, 1 the log is not readable as an itasc log, 2 usage\n";

int run_report(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string log, html;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-o" || a == "--output") {
      if (i + 1 >= args.size()) {
        err << "itasc report: " << a << " takes a file name\n" << kUsageText;
        return kUsage;
      }
      html = args[++i];
    } else if (!a.empty() && a[0] == '-') {
      err << "itasc report: unknown option " << a << "\n" << kUsageText;
      return kUsage;
    } else if (log.empty()) {
      log = a;
    } else {
      err << "itasc report: one log at a time (got " << log << " and " << a << ")\n";
      return kUsage;
    }
  }
  if (log.empty() || html.empty()) {
    err << kUsageText;
    return kUsage;
  }
  Diagnostics diags;
  const bool ok = report::write_report(log, html, {}, diags);
  render_text(out, diags);
  if (!ok) return kModelErrors;
  out << "itasc report: wrote " << html << '\n';
  return kOk;
}

const CommandRegistrar reg{{"report", "the browser report of a run, from its log", kUsageText,
                            run_report}};

}  // namespace
}  // namespace itasc::cli
