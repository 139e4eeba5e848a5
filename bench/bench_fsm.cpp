// The statechart inside a 1 kHz loop: a step with nothing to do, and a transition between two
// leaf states (with and without Lua entry actions).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"
#include "ratio.hpp"

ITASC_BENCH_TARGET("Fsm/StepIdle", 0.0, 1e3);
ITASC_BENCH_TARGET("Fsm/LeafToLeaf", 0.0, 5e3);
ITASC_BENCH_TARGET("Fsm/LeafToLeafLuaEntry", 0.0, 20e3);

namespace {

struct BenchChart {
  std::string dir;
  std::unique_ptr<itasc::fsm::FsmHost> host;
  std::unique_ptr<itasc::fsm::Chart> chart;

  explicit BenchChart(const char* text) {
    dir = (std::filesystem::temp_directory_path() / "itasc_bench_fsm").string();
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/chart.lua";
    std::ofstream(path) << text;
    host = std::make_unique<itasc::fsm::FsmHost>(dir);
    itasc::Diagnostics d;
    itasc::fsm::ChartLoadOptions o;
    o.external_events = {"e_go"};
    chart = host->load(path, d, o);
    // A chart that cannot start is no benchmark: the case sees no chart and says so.
    if (chart && chart->run().status != itasc::fsm::StepStatus::Idle) chart.reset();
  }
};

const char* const kTwoLeaves = R"(
return rfsm.state {
  a = rfsm.state{}, b = rfsm.state{},
  running = rfsm.state{ x = rfsm.state{}, rfsm.transition{ src = 'initial', tgt = 'x' } },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_go'} },
  rfsm.transition{ src = 'a', tgt = 'running', events = {'e_run'} },
}
)";

const char* const kTwoLeavesLua = R"(
count = 0
return rfsm.state {
  a = rfsm.state{ entry = function() count = count + 1 end },
  b = rfsm.state{ entry = function() count = count + 1 end },
  rfsm.transition{ src = 'initial', tgt = 'a' },
  rfsm.transition{ src = 'a', tgt = 'b', events = {'e_go'} },
  rfsm.transition{ src = 'b', tgt = 'a', events = {'e_go'} },
}
)";

void BM_StepIdle(benchmark::State& state) {
  BenchChart b(kTwoLeaves);
  if (!b.chart) {
    state.SkipWithError("chart did not load");
    return;
  }
  for (auto _ : state) {
    const itasc::fsm::StepResult r = b.chart->step(1);
    benchmark::DoNotOptimize(r);
  }
}

void leaf_to_leaf(benchmark::State& state, const char* text) {
  BenchChart b(text);
  if (!b.chart) {
    state.SkipWithError("chart did not load");
    return;
  }
  const itasc::fsm::EventId go = b.chart->model().find_event("e_go");
  for (auto _ : state) {
    b.chart->send_event(go);
    const itasc::fsm::StepResult r = b.chart->step(1);
    benchmark::DoNotOptimize(r);
  }
}

void BM_LeafToLeaf(benchmark::State& state) { leaf_to_leaf(state, kTwoLeaves); }
void BM_LeafToLeafLua(benchmark::State& state) { leaf_to_leaf(state, kTwoLeavesLua); }

}  // namespace

BENCHMARK(BM_StepIdle)->Name("Fsm/StepIdle/itasc");
BENCHMARK(BM_LeafToLeaf)->Name("Fsm/LeafToLeaf/itasc");
BENCHMARK(BM_LeafToLeafLua)->Name("Fsm/LeafToLeafLuaEntry/itasc");
