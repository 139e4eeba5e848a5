#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ratio.hpp"
#include "scaling_report.hpp"

namespace itasc::bench {
namespace {

struct TargetSpec {
  double min_speedup = 0.0;
  double max_median_ns = 0.0;
};

std::map<std::string, TargetSpec>& targets() {
  static std::map<std::string, TargetSpec> t;
  return t;
}

// Keeps the console output and remembers, per benchmark, its median real time (or its single
// run's time when there are no repetitions).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const double ns = r.GetAdjustedRealTime() * to_ns(r.time_unit);
      const std::string name = case_name(r.run_name);
      // A case's failures (its not_ok counter, or an error that ended it): the largest of a run.
      if (r.error_occurred) not_ok_[name] = std::max(not_ok_[name], 1.0);
      if (r.aggregate_name != "stddev" && r.aggregate_name != "cv") {
        const auto c = r.counters.find("not_ok");
        if (c != r.counters.end()) not_ok_[name] = std::max(not_ok_[name], c->second.value);
      }
      const double cpu_ns = r.GetAdjustedCPUTime() * to_ns(r.time_unit);
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") medians_[name] = ns, cpu_medians_[name] = cpu_ns;
      } else if (!medians_.count(name) || r.repetitions <= 1) {
        singles_[name].push_back(ns);
        cpu_singles_[name].push_back(cpu_ns);
      }
    }
  }

  void PrintScaling(const std::string& svg_path, const std::string& svg_note) const {
    print_scaling(all_medians(medians_, singles_), all_medians(cpu_medians_, cpu_singles_), not_ok_,
                  svg_path, svg_note);
  }

  static std::map<std::string, double> all_medians(
      const std::map<std::string, double>& medians,
      const std::map<std::string, std::vector<double>>& singles) {
    std::map<std::string, double> med = medians;
    for (const auto& [name, v] : singles) {
      if (med.count(name)) continue;
      std::vector<double> s = v;
      std::sort(s.begin(), s.end());
      med[name] = s[s.size() / 2];
    }
    return med;
  }

  void PrintSummary() const {
    const std::map<std::string, double> med = all_medians(medians_, singles_);
    // The CPU-time speed-up beside it: on a shared machine the real times include the time the
    // case waited for a core, which the CPU times do not.
    const std::map<std::string, double> cpu = all_medians(cpu_medians_, cpu_singles_);
    const auto cpu_ratio = [&](const std::string& base, const std::string& ours) {
      const auto b = cpu.find(base), o = cpu.find(ours);
      return b == cpu.end() || o == cpu.end() || o->second <= 0.0 ? 0.0 : b->second / o->second;
    };
    std::printf("\n%-52s %14s %14s %9s %9s  %s\n", "case (median real time)", "itasc", "baseline",
                "speed-up", "(CPU)", "target");
    for (const auto& [name, ns] : med) {
      const auto slash = name.rfind("/itasc");
      if (slash == std::string::npos || slash + 6 != name.size()) continue;
      const std::string kase = name.substr(0, slash);
      // Every baseline of the case: "<case>/baseline" and "<case>/baseline_<what>"; the target
      // holds against the fastest of them.
      std::vector<std::pair<std::string, double>> bases;
      for (const auto& [other, other_ns] : med) {
        const std::string prefix = kase + "/baseline";
        if (other.compare(0, prefix.size(), prefix) != 0) continue;
        if (other.size() != prefix.size() && other[prefix.size()] != '_') continue;
        bases.emplace_back(other.size() == prefix.size() ? "" : other.substr(prefix.size() + 1),
                           other_ns);
      }
      double fastest = 0.0;
      for (const auto& b : bases) fastest = fastest == 0.0 ? b.second : std::min(fastest, b.second);
      const auto tgt = targets().find(kase);
      char buf[128];
      if (bases.empty()) {
        std::printf("%-52s %11.3f us %14s %9s %9s  ", kase.c_str(), ns / 1e3, "-", "-", "-");
        std::string verdict = "-";
        if (tgt != targets().end() && tgt->second.max_median_ns > 0) {
          std::snprintf(buf, sizeof buf, "< %.0f us: %s", tgt->second.max_median_ns / 1e3,
                        ns <= tgt->second.max_median_ns ? "met" : "NOT MET");
          verdict = buf;
        }
        std::printf("%s\n", verdict.c_str());
        continue;
      }
      for (const auto& [what, base_ns] : bases) {
        const double speedup = base_ns / ns;
        const std::string label = what.empty() ? kase : kase + " [" + what + "]";
        const double cpu_speedup =
            cpu_ratio(kase + "/baseline" + (what.empty() ? "" : "_" + what), name);
        std::printf("%-52s %11.3f us %11.3f us %8.2fx %8.2fx  ", label.c_str(), ns / 1e3,
                    base_ns / 1e3, speedup, cpu_speedup);
        std::string verdict = "-";
        if (base_ns == fastest && tgt != targets().end()) {
          verdict.clear();
          if (tgt->second.min_speedup > 0) {
            std::snprintf(buf, sizeof buf, ">= %.1fx%s: %s", tgt->second.min_speedup,
                          bases.size() > 1 ? " (the fastest baseline)" : "",
                          speedup >= tgt->second.min_speedup ? "met" : "NOT MET");
            verdict = buf;
          }
          if (tgt->second.max_median_ns > 0) {
            std::snprintf(buf, sizeof buf, "%s< %.0f us: %s", verdict.empty() ? "" : "; ",
                          tgt->second.max_median_ns / 1e3,
                          ns <= tgt->second.max_median_ns ? "met" : "NOT MET");
            verdict += buf;
          }
          if (verdict.empty()) verdict = "-";
        }
        std::printf("%s\n", verdict.c_str());
      }
    }
  }

 private:
  // The name without the suffixes Google Benchmark adds for ->Iterations(n) and
  // ->UseManualTime(), so "Case/itasc" pairs and targets match whatever options a case uses.
  static std::string case_name(const benchmark::BenchmarkName& n) {
    benchmark::BenchmarkName copy = n;
    copy.iterations.clear();
    copy.time_type.clear();
    copy.min_time.clear();
    copy.repetitions.clear();
    return copy.str();
  }
  static double to_ns(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kNanosecond:
        return 1.0;
      case benchmark::kMicrosecond:
        return 1e3;
      case benchmark::kMillisecond:
        return 1e6;
      case benchmark::kSecond:
        return 1e9;
    }
    return 1.0;
  }
  std::map<std::string, double> medians_;
  std::map<std::string, std::vector<double>> singles_;
  std::map<std::string, double> not_ok_;
  std::map<std::string, double> cpu_medians_;
  std::map<std::string, std::vector<double>> cpu_singles_;
};

}  // namespace

Target::Target(std::string name, double min_speedup, double max_median_ns) {
  targets()[std::move(name)] = {min_speedup, max_median_ns};
}

}  // namespace itasc::bench

int main(int argc, char** argv) {
  // Our own options (before Google Benchmark sees the arguments):
  //   --itasc_scaling_svg=FILE   write the scaling plot (bench/scaling.svg) to FILE
  //   --itasc_svg_note=TEXT      a line under the plot (the machine, the load)
  std::string svg, note;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--itasc_scaling_svg=", 0) == 0) {
      svg = a.substr(20);
    } else if (a.rfind("--itasc_svg_note=", 0) == 0) {
      note = a.substr(17);
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  itasc::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintSummary();
  reporter.PrintScaling(svg, note);
  benchmark::Shutdown();
  return 0;
}
