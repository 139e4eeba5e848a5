// Loading a model: runs the model file in the sandbox with the paper's constructors as globals
// (Application, iTASC/iTaSC, tasks, Task, Robot, Object, SceneElement, Frame, Rotation, Vector,
// TaskSetting, Solver, VKC, CC, FSM, SetpointGenerator, Driver) and copies the returned value out
// as a located value tree.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/dsl/sandbox.hpp"
#include "itasc/dsl/value.hpp"

namespace itasc::dsl {

// The constructor globals, in the paper's order (iTaSC is an alias of iTASC).
const std::vector<std::string>& constructor_names();

// A model is a few kilobytes of tables: 16 MiB leaves ample room and lets a memory bomb end in
// a fraction of a second (filling fresh pages is what takes the time).
inline SandboxLimits model_limits() {
  SandboxLimits l;
  l.max_memory_bytes = std::size_t{16} << 20;
  return l;
}

struct LoadOptions {
  SandboxLimits limits = model_limits();
  std::vector<std::string> extra_roots;  // folders besides the model's own that include may read
};

struct LoadResult {
  Value root;                       // what the model file returned
  std::vector<std::string> files;   // the model file and every file it included, in load order
};

// Runs `path` and returns its value tree; nullopt after adding exactly one diagnostic when the
// file cannot be run (unreadable, syntax error, runtime error, a sandbox limit) or returns no
// table.
[[nodiscard]] std::optional<LoadResult> load_model(const std::string& path, const LoadOptions& options,
                                     Diagnostics& diags);

}  // namespace itasc::dsl
