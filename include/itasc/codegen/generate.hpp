// Code generation, M1 -> M0: a verified, compiled model::Model becomes the files of a deployment
// for one platform. The generators only walk the immutable Model and read the deployment facts
// (merged component properties, URDF frames) with the runtime's own readers; they never change
// what the model means.
//
//   Diagnostics diags;
//   auto m = model::load_and_check("app.lua", options, diags);       // verify first
//   std::optional<codegen::Output> out = codegen::generate(*m, codegen::Target::Dot, {}, diags);
//   codegen::write_output(*out, "out/", /*force=*/false);            // refuses an existing folder
//
// Output is in memory first, so tests compare and parse it without touching the disk.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/model/model.hpp"

namespace itasc::codegen {

enum class Target : std::uint8_t {
  Dot,     // Graphviz: the model diagram and one diagram per statechart
  Orocos,  // the original iTaSC's Orocos deployment: .ops and rttlua scripts, .cpf files, tables
  Cpp,     // a standalone C++ program with the model compiled in, built with find_package(itasc)
  Ros,     // a ROS 1 package: the cpp program as a node with itasc::RosDriver, a launch file
};

std::string_view target_name(Target t);  // "dot", "orocos", "cpp", "ros"
std::optional<Target> parse_target(std::string_view name);
std::span<const std::string_view> target_names();  // every name parse_target accepts

// One generated file: a path relative to the output folder, and its text.
struct File {
  std::string path;
  std::string text;
  bool executable = false;
};

struct Output {
  std::vector<File> files;                        // in the order they were generated
  const File* find(std::string_view path) const;  // nullptr when absent
};

struct Options {
  // For the readme of the output and the comments in generated files: how the model was named
  // on the command line (the model's own file path when empty).
  std::string model_label;
};

// The files of `target` for a model that passed every check of `itasc check` (callers verify
// first: a model with errors is not a deployment). Problems the generator itself finds (a file
// that disappeared since the check) are diagnostics; nullopt when there is an error.
std::optional<Output> generate(const model::Model& m, Target target, const Options& options,
                               Diagnostics& diags);

// Writes every file below `dir` (created). An existing `dir` is refused unless `force`, then
// files are overwritten (other files in it stay). Returns the error message, or nullopt.
std::optional<std::string> write_output(const Output& out, const std::string& dir, bool force);

}  // namespace itasc::codegen
