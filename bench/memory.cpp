// itasc_bench_memory APP.lua: what setting up an application costs in memory, for the benchmark
// program's Memory/* cases (bench_memory.cpp runs it as a child process, so that the allocation
// counter of tests/support, linked here, never slows the timed cases). It loads and checks the
// application, then deploys it as `itasc run` does (engine, driver, open, start), and prints
//   load_allocations=N load_bytes=B deploy_allocations=N deploy_bytes=B
// allocations: heap allocations made (tests/support/alloc_counter); bytes: heap bytes still in use
// after the step (glibc mallinfo2, in use + mmapped, after minus before). Exit 1 on a failure.
#include <malloc.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "alloc_counter.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"

namespace {
long long heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<long long>(m.uordblks + m.hblkhd);
}
}  // namespace

int main(int argc, char** argv) {
  namespace rt = itasc::runtime;
  if (argc != 2) {
    std::fprintf(stderr, "usage: itasc_bench_memory APP.lua\n");
    return 2;
  }
  itasc::Diagnostics diags;
  const itasc::model::Catalog catalog = rt::runtime_catalog();
  itasc::model::LoadOptions lo;
  lo.catalog = &catalog;
  const long long h0 = heap_in_use();
  std::size_t load_allocs = 0;
  std::optional<itasc::model::Model> model;
  {
    itasc::testing::AllocationCounter counter;
    model = itasc::model::load_and_check(argv[1], lo, diags);
    load_allocs = counter.count();
  }
  const long long h1 = heap_in_use();
  if (!model) {
    std::fprintf(stderr, "itasc_bench_memory: %s does not check\n", argv[1]);
    itasc::render_text(std::cerr, diags);
    return 1;
  }
  std::size_t deploy_allocs = 0;
  std::unique_ptr<rt::Engine> engine;
  std::unique_ptr<rt::Driver> driver;
  rt::Measured measured;
  rt::Command command;
  bool started = false;
  {
    itasc::testing::AllocationCounter counter;
    engine = rt::Engine::deploy(*model, {}, diags);
    if (engine) {
      driver = rt::make_driver(*engine, diags);
      measured = engine->make_measured();
      command = engine->make_command();
      if (driver && driver->open(measured, diags)) {
        engine->connect(driver.get());
        started = engine->start(measured).ok();
      }
    }
    deploy_allocs = counter.count();
  }
  const long long h2 = heap_in_use();
  if (!started) {
    std::fprintf(stderr, "itasc_bench_memory: %s does not deploy and start\n", argv[1]);
    itasc::render_text(std::cerr, diags);
    return 1;
  }
  std::printf("load_allocations=%zu load_bytes=%lld deploy_allocations=%zu deploy_bytes=%lld\n",
              load_allocs, h1 - h0, deploy_allocs, h2 - h1);
  return 0;
}
