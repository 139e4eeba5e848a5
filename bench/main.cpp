#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ratio.hpp"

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
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") medians_[name] = ns;
      } else if (!medians_.count(name) || r.repetitions <= 1) {
        singles_[name].push_back(ns);
      }
    }
  }

  void PrintSummary() const {
    std::map<std::string, double> med = medians_;
    for (const auto& [name, v] : singles_) {
      if (med.count(name)) continue;
      std::vector<double> s = v;
      std::sort(s.begin(), s.end());
      med[name] = s[s.size() / 2];
    }
    std::printf("\n%-52s %14s %14s %9s  %s\n", "case (median real time)", "itasc", "baseline",
                "speed-up", "target");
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
        std::printf("%-52s %11.3f us %14s %9s  ", kase.c_str(), ns / 1e3, "-", "-");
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
        std::printf("%-52s %11.3f us %11.3f us %8.2fx  ", label.c_str(), ns / 1e3, base_ns / 1e3,
                    speedup);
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
};

}  // namespace

Target::Target(std::string name, double min_speedup, double max_median_ns) {
  targets()[std::move(name)] = {min_speedup, max_median_ns};
}

}  // namespace itasc::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  itasc::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintSummary();
  benchmark::Shutdown();
  return 0;
}
