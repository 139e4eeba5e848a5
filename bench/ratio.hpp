// Benchmarks come in pairs measured in the same run: "<case>/itasc" and "<case>/baseline" (more
// baselines: "<case>/baseline_<what>", e.g. a second library). The program prints, for every
// baseline, both medians and the speed-up; a target makes it say whether the speed-up against the
// fastest baseline reaches it. A case without a baseline may have an absolute target in
// nanoseconds.
#pragma once

#include <string>

namespace itasc::bench {

struct Target {
  Target(std::string name, double min_speedup, double max_median_ns = 0.0);
};

}  // namespace itasc::bench

#define ITASC_BENCH_CONCAT2(a, b) a##b
#define ITASC_BENCH_CONCAT(a, b) ITASC_BENCH_CONCAT2(a, b)
// ITASC_BENCH_TARGET("PR2/FkJacobian", 5.0) : itasc must be at least 5x faster than the baseline.
// ITASC_BENCH_TARGET("Humanoid/HQP", 0.0, 200e3) : itasc median must be under 200 us.
#define ITASC_BENCH_TARGET(name, ...) \
  static ::itasc::bench::Target ITASC_BENCH_CONCAT(itasc_bench_target_, __LINE__)(name, __VA_ARGS__)
