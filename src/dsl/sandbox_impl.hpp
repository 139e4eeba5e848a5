// Inside the sandbox: its state, shared by sandbox.cpp (running files, budgets, positions) and
// sandbox_lib.cpp (the standard library as a model sees it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "itasc/dsl/sandbox.hpp"

struct lua_State;

namespace itasc::dsl {

struct Sandbox::Impl {
  Sandbox* self = nullptr;
  lua_State* L = nullptr;  // the main thread, once made
  std::size_t memory_used = 0;
  std::size_t memory_limit = 0;
  bool memory_hit = false;
  std::uint64_t instructions = 0;
  std::uint64_t instruction_limit = 0;
  bool instruction_hit = false;
  double cpu_deadline = 0;  // thread CPU seconds
  bool time_hit = false;
  int evaluating = 0;       // call_protected frames running: the CPU deadline applies
  unsigned charges = 0;     // C-side charges since the clock was last read
  std::size_t printed = 0;  // bytes print() wrote in this evaluation
  int include_depth = 0;
  // Where the script was at the last budget check (chunk index, line): a memory error may unwind
  // before anything else learns where it happened.
  int last_chunk = 0;
  int last_line = 0;
  std::string current_file;  // the file run_file is running, for errors without a position
  // Set by `include` before it raises, so the run knows the failure was not the script's.
  RunStatus include_status = RunStatus::Ok;
  // Files are loaded as chunks named "=@<n>" (chunks[n - 1] is the file): Lua cuts chunk names
  // longer than LUA_IDSIZE in messages and tracebacks, a short alias never is, and is mapped
  // back to the full path wherever Lua's positions become diagnostics.
  std::vector<std::string> chunks;
  char file_error[512] = {0};  // why load_file_chunk could not read a file
  // The position of the error being raised, as the sandbox saw it (chunk index, line): from the
  // stack, never from the text of a message, which the model writes.
  int err_chunk = 0;
  int err_line = 0;
  int err_type = -1;  // the Lua type of an error object that is no message; -1 for a message
};

namespace detail {

constexpr int kHookEvery = 1000;  // instructions between budget checks
// An allocation this large reads the CPU clock: a loop of few instructions that copies megabytes
// per turn (`s .. 'y'`) would otherwise run far past the deadline between two hooks.
constexpr std::size_t kClockedAllocation = std::size_t{64} << 10;

Sandbox::Impl* impl_of(lua_State* L);
bool limit_hit(const Sandbox::Impl* impl);
// The 1-based chunk index of lua_Debug::source, 0 for a chunk that is no file of the sandbox.
int chunk_index(const Sandbox::Impl* impl, const char* source);
// Records the innermost position in a file of the sandbox on L's stack as the error's position.
void record_innermost(lua_State* L, Sandbox::Impl* impl);
// Work done in C on the model's behalf, as instructions: raises the limit error (longjmp, so no
// C++ object may be alive in the caller) when the budget or the CPU time is exhausted.
void charge(lua_State* L, std::uint64_t instructions);
// Replaces the standard functions a model could use to escape a limit (sandbox_lib.cpp).
void install_guarded_library(lua_State* L);

}  // namespace detail
}  // namespace itasc::dsl
