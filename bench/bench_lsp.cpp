// `itasc lsp` while a user types (issue 18): the time from a textDocument/didChange of tasks.lua
// of the drawer model (examples/02_open_drawer) to the publishDiagnostics it causes, measured on
// lsp::Server::handle(), the call `itasc lsp` makes for every message (the stdio framing around it
// is not timed). Each change re-checks the whole application as `itasc check` does: the sandboxed
// Lua of app.lua, itasc.lua and tasks.lua, the statecharts, the .cpf files, the URDFs.
//   LspDidChange/itasc  100 edits per repetition: a CC gain changed (a clean model) three times in
//                       four, a misspelt field (two diagnostics) the fourth. Reports the median
//                       and the 99th percentile of the 100 edits (median_ms, p99_ms); the row's
//                       time is the median.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "itasc/lsp/server.hpp"
#include "ratio.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

ITASC_BENCH_TARGET("LspDidChange", 0.0, 30e6);  // the target: a median under 30 ms

constexpr int kEdits = 100;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) std::abort();  // the example changed: the edits must follow it
  return text.replace(at, from.size(), to);
}

json message(const std::string& method, json params, int id = 0) {
  json m = {{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
  if (id != 0) m["id"] = id;
  return m;
}

bool publishes(const std::vector<std::string>& out, const std::string& uri) {
  for (const std::string& s : out) {
    const json m = json::parse(s);
    if (m.value("method", "") == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri)
      return true;
  }
  return false;
}

void LspDidChange(benchmark::State& state) {
  const std::string dir = std::string(ITASC_SOURCE_DIR) + "/examples/02_open_drawer";
  const std::string tasks_uri = "file://" + dir + "/tasks.lua";
  const std::string saved = read(dir + "/tasks.lua");
  itasc::lsp::Server server;
  auto send = [&](const json& m) { return server.handle(m.dump()); };
  send(message("initialize", {{"rootUri", "file://" + dir}, {"capabilities", json::object()}}, 1));
  send(message("initialized", json::object()));
  auto open = [&](const std::string& file, const std::string& text) {
    send(message("textDocument/didOpen", {{"textDocument",
                                           {{"uri", "file://" + dir + "/" + file},
                                            {"languageId", "lua"},
                                            {"version", 1},
                                            {"text", text}}}}));
  };
  open("app.lua", read(dir + "/app.lua"));
  open("tasks.lua", saved);

  std::vector<double> ms;
  int version = 1;
  for (auto _ : state) {
    ms.clear();
    for (int i = 0; i < kEdits; ++i) {
      const std::string text =
          i % 4 == 3 ? replaced(saved, "    name = \"open_drawer\"", "    nme = \"open_drawer\"")
                     : replaced(saved, "Kp = 5.0", "Kp = 5." + std::to_string(i + 1));
      const json change = message("textDocument/didChange",
                                  {{"textDocument", {{"uri", tasks_uri}, {"version", ++version}}},
                                   {"contentChanges", json::array({{{"text", text}}})}});
      const std::string body = change.dump();
      const auto t0 = Clock::now();
      const std::vector<std::string> out = server.handle(body);
      const auto t1 = Clock::now();
      if (!publishes(out, tasks_uri)) {
        state.SkipWithError("a didChange published no diagnostics for tasks.lua");
        return;
      }
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    state.SetIterationTime(ms[kEdits / 2] / 1e3);  // the median edit is the row's time
  }
  // Nearest rank: the 99th of 100 sorted edits.
  state.counters["median_ms"] = ms[kEdits / 2];
  state.counters["p99_ms"] = ms[(99 * kEdits + 99) / 100 - 1];
  state.counters["max_ms"] = ms.back();
}
BENCHMARK(LspDidChange)
    ->Name("LspDidChange/itasc")
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
