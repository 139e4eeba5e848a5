// libFuzzer target: the statechart loader and checker (rFSM files), then stepping what loaded:
// every event the chart names is sent in turn, with itasc.raise installed, for a few rounds.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_files.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace itasc;
  fuzz::clear_scratch();
  const std::string path =
      fuzz::write_scratch("chart.lua", std::string_view(reinterpret_cast<const char*>(data), size));
  dsl::SandboxLimits limits;
  limits.max_instructions = 200'000;
  limits.max_memory_bytes = std::size_t{16} << 20;
  Diagnostics diags;
  {
    fsm::FsmHost host(fuzz::scratch_dir().string(), limits);
    fsm::EventBus bus;
    bus.install(host);
    std::unique_ptr<fsm::Chart> chart = host.load(path, diags);
    if (chart) {
      chart->run_limits().max_steps = 1000;
      bus.attach(*chart, fsm::ChartLevel::Application, "application");
      const std::size_t events = chart->model().events.size();
      for (std::size_t round = 0; round < 8; ++round) {
        if (events > 0) chart->send_event(chart->model().events[round % events]);
        (void)bus.run_all(10);
      }
      diags.append(chart->take_diagnostics());
      bus.detach(*chart);
    }
  }
  std::ostringstream sink;
  render_text(sink, diags);
  render_json(sink, diags);
  return 0;
}
