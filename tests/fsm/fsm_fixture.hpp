// Shared by the fsm tests: charts written inline to a temporary folder, a `trace(...)` host
// function and an observer recording entries, exits and effects in order.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "itasc/fsm/chart.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::fsm::testing {

class Recorder : public ChartObserver {
 public:
  std::vector<std::string> log;
  void on_enter(const Chart& c, NodeId s) override { log.push_back("enter " + c.model().nodes[s].fqn); }
  void on_exit(const Chart& c, NodeId s) override { log.push_back("exit " + c.model().nodes[s].fqn); }
};

class FsmTest : public ::testing::Test {
 protected:
  FsmTest() {
    // Short: Lua shortens long chunk names in its messages ("...").
    static int counter = 0;
    dir_ = (std::filesystem::temp_directory_path() /
            ("itfsm" + std::to_string(::getpid()) + "_" + std::to_string(++counter)))
               .string();
    std::filesystem::create_directories(dir_);
    make_host({});
  }

  void make_host(const dsl::SandboxLimits& limits) {
    host_.reset();
    host_ = std::make_unique<FsmHost>(dir_, limits);
    host_->register_function("trace", [this](const HostCall& c) {
      std::string line;
      for (const HostArg& v : c.args) {
        if (!line.empty()) line += ' ';
        if (auto* s = std::get_if<std::string_view>(&v)) line += *s;
        if (auto* d = std::get_if<double>(&v)) line += std::to_string(static_cast<long>(*d));
        if (auto* b = std::get_if<bool>(&v)) line += *b ? "true" : "false";
      }
      trace.push_back(line);
      return HostReply::ok();
    });
  }
  ~FsmTest() override {
    host_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }

  std::unique_ptr<Chart> load(const std::string& name, const std::string& text,
                              const ChartLoadOptions& options = {}) {
    return host_->load(write(name, text), diags, options);
  }

  std::string diag_lines() const {
    std::string out;
    for (const Diagnostic& d : diags.items()) out += format_line(d) + "\n";
    return out;
  }

  std::string dir_;
  std::unique_ptr<FsmHost> host_;
  std::vector<std::string> trace;
  Diagnostics diags;
};

}  // namespace itasc::fsm::testing
