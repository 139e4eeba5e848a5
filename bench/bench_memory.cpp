// Memory of a deployment, for the drawer example and the 112-joint synthetic case (6 levels, HQP):
//   Memory/<case>  counters: load_allocs / load_kB (loading and checking the model: Lua, the
//     URDFs), deploy_allocs / deploy_kB (Engine::deploy, the driver, start: what the control loop
//     then works in; kB still held, not freed temporaries), from itasc_bench_memory (memory.cpp),
//     and run_maxrss_kB: the peak resident size of a whole `itasc run --quiet` of the application
//     (the drawer to its end, the synthetic case for 0.5 s of simulated time), from wait4's rusage.
// Both are child processes: the timed cases of this program run without an allocation counter.
// The time column is that of the two processes and means nothing.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "synthetic.hpp"

extern char** environ;

namespace {

// Runs argv, its stdout into `out` (or discarded); returns the exit status, -1 on a failure to
// start; maxrss_kb: the child's peak resident size.
int run(std::vector<std::string> args, std::string* out, long& maxrss_kb) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (out) {
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  } else {
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  }
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  char buf[4096];
  ssize_t got = 0;
  while ((got = read(fds[0], buf, sizeof buf)) > 0)
    if (out) out->append(buf, static_cast<std::size_t>(got));
  close(fds[0]);
  int status = 0;
  struct rusage ru {};
  if (wait4(pid, &status, 0, &ru) != pid) return -1;
  maxrss_kb = ru.ru_maxrss;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

long long field(const std::string& text, const std::string& key) {
  const auto at = text.find(key + "=");
  return at == std::string::npos ? -1 : std::stoll(text.substr(at + key.size() + 1));
}

void Memory(benchmark::State& state, bool synthetic) {
  const std::string app = synthetic
                              ? itasc::bench::write_synthetic_app(16, 6, true)
                              : std::string(ITASC_SOURCE_DIR) + "/examples/02_open_drawer/app.lua";
  for (auto _ : state) {
    std::string out;
    long rss = 0;
    if (run({ITASC_BENCH_MEMORY, app}, &out, rss) != 0) {
      state.SkipWithError("itasc_bench_memory failed");
      return;
    }
    std::vector<std::string> cmd{ITASC_BINARY, "run", app, "--quiet"};
    if (synthetic) cmd.insert(cmd.end(), {"--duration", "0.5"});
    long run_rss = 0;
    if (run(cmd, nullptr, run_rss) != 0) {
      state.SkipWithError("itasc run failed");
      return;
    }
    state.counters["load_allocs"] = static_cast<double>(field(out, "load_allocations"));
    state.counters["load_kB"] = static_cast<double>(field(out, "load_bytes")) / 1024.0;
    state.counters["deploy_allocs"] = static_cast<double>(field(out, "deploy_allocations"));
    state.counters["deploy_kB"] = static_cast<double>(field(out, "deploy_bytes")) / 1024.0;
    state.counters["run_maxrss_kB"] = static_cast<double>(run_rss);
  }
}
BENCHMARK_CAPTURE(Memory, drawer, false)
    ->Name("Memory/drawer")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Memory, n112_L6_hqp, true)
    ->Name("Memory/n112_L6_HQP")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
