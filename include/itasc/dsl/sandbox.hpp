// The Lua sandbox that model files and FSM files run in. A model is code from someone else: no
// os, io, debug, package, C modules, binary chunks or finalizers (__gc); includes only below the
// allowed roots (itasc/core/files.hpp); per evaluation an instruction budget (work the string and
// table libraries do in C counts too), a CPU-time deadline and a memory limit, each ending in one
// clear diagnostic at the file and line where it struck. Positions in diagnostics come from the
// sandbox's own records (chunks it loaded, frames on the stack), never from the text of a message,
// which the model writes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/files.hpp"

struct lua_State;

namespace itasc::dsl {

struct SandboxLimits {
  std::uint64_t max_instructions = 10'000'000;  // per run_file / call_protected / reset_budget
  std::size_t max_memory_bytes = 64u << 20;     // whole state
  int max_include_depth = 32;
  // Per evaluation too, in CPU seconds of the calling thread: the backstop for work that
  // instructions do not measure. A model evaluates in milliseconds.
  double max_cpu_seconds = 2.0;
};

// Why a protected run ended.
enum class RunStatus : std::uint8_t {
  Ok,
  SyntaxError,
  RuntimeError,
  InstructionLimit,
  MemoryLimit,
  TimeLimit,
  FileNotFound,
  IncludeOutsideRoot,
};

std::string_view run_status_name(RunStatus s);

class Sandbox {
 public:
  // `root_dir` is the model's folder: `include "x.lua"` resolves against the including file's
  // folder and must stay below one of the roots (this one and those added later).
  explicit Sandbox(std::string root_dir, SandboxLimits limits = {});
  ~Sandbox();
  Sandbox(const Sandbox&) = delete;
  Sandbox& operator=(const Sandbox&) = delete;

  void add_root(std::string dir);  // e.g. the project's own FSM library folder
  lua_State* state() { return L_; }
  const SandboxLimits& limits() const { return limits_; }

  // Runs a file as a chunk, leaving `nresults` values on the stack when Ok. Any failure adds
  // exactly one diagnostic (with file:line where Lua knows it, `what` as its model path) to
  // `diags` and leaves nothing on the stack. `path` is kept as written, for messages.
  RunStatus run_file(const std::string& path, int nresults, Diagnostics& diags,
                     const std::string& what = "");

  // Calls the function on top of the stack below `nargs` arguments with a fresh instruction
  // budget, as lua_pcall would; any failure adds one diagnostic with `what` as its model path.
  RunStatus call_protected(int nargs, int nresults, const std::string& what, Diagnostics& diags);

  // A fresh instruction budget, for callers that resume coroutines themselves. After a resume
  // that failed, `limit_status()` tells whether a limit (not the script) ended it.
  void reset_budget();
  RunStatus limit_status() const;

  // Turns the error object on top of the stack (from a failed pcall/resume) into one diagnostic,
  // and pops it. `status` is the Lua status code the failure returned.
  RunStatus report_error(int status, const std::string& what, Diagnostics& diags);

  // The files loaded so far (the model and everything it included), in load order.
  const std::vector<std::string>& loaded_files() const { return loaded_; }

  struct Impl;

 private:
  lua_State* L_ = nullptr;
  SandboxLimits limits_;
  Impl* impl_ = nullptr;
  FileScope scope_;  // where run_file and include may read
  std::vector<std::string> loaded_;

  friend struct SandboxAccess;
};

// The sandbox loads files as chunks named by short aliases ("=@1", "=@2", ...): Lua cuts longer
// chunk names (LUA_IDSIZE, ~60 characters) in its messages and tracebacks, which would lose the
// file of a model in a long path. These map Lua's names back, for code that turns Lua positions
// into diagnostics (lua_State of a Sandbox only).
//
// The file of a chunk, from lua_Debug::source; empty for chunks that are no file.
std::string_view chunk_file(lua_State* L, const char* source);
// `text` (a Lua message, a traceback) with every alias position ("@1:12:") naming its file.
std::string map_chunk_names(lua_State* L, std::string_view text);

// For hosts that resume coroutines themselves: call on a coroutine whose resume failed (its error
// object on top, its stack not yet unwound) before moving the error out, so the diagnostic names
// the line in the coroutine where it happened.
void note_error_position(lua_State* co);

}  // namespace itasc::dsl
