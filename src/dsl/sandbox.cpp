#include "itasc/dsl/sandbox.hpp"

#include <lua.hpp>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

#include "itasc/core/files.hpp"
#include "sandbox_impl.hpp"

namespace itasc::dsl {

namespace fs = std::filesystem;
using detail::impl_of;
using detail::kHookEvery;

std::string_view run_status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Ok:
      return "ok";
    case RunStatus::SyntaxError:
      return "syntax error";
    case RunStatus::RuntimeError:
      return "runtime error";
    case RunStatus::InstructionLimit:
      return "instruction limit";
    case RunStatus::MemoryLimit:
      return "memory limit";
    case RunStatus::TimeLimit:
      return "CPU time limit";
    case RunStatus::FileNotFound:
      return "file not found";
    case RunStatus::IncludeOutsideRoot:
      return "include outside the model folder";
  }
  return "?";
}

namespace {

const char* const kImplKey = "itasc.sandbox";

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The 1-based index of a chunk alias at `p` ("@<digits>"), with its length; 0 if none.
std::size_t alias_at(std::string_view text, std::size_t p, std::size_t* len) {
  if (p >= text.size() || text[p] != '@') return 0;
  std::size_t i = p + 1, n = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) && i - p < 10) {
    n = 10 * n + static_cast<std::size_t>(text[i] - '0');
    ++i;
  }
  if (i == p + 1) return 0;
  *len = i - p;
  return n;
}

// The position Lua writes in front of a message, "@<n>:<line>: ": its length (0 if none).
std::size_t position_prefix(const char* msg, std::size_t len, int* chunk, int* line) {
  const std::string_view text(msg, len);
  std::size_t alen = 0;
  const std::size_t n = alias_at(text, 0, &alen);
  if (n == 0 || alen >= len || text[alen] != ':') return 0;
  std::size_t i = alen + 1;
  long l = 0;
  while (i < len && std::isdigit(static_cast<unsigned char>(text[i])) && l < 100'000'000) {
    l = 10 * l + (text[i] - '0');
    ++i;
  }
  if (i == alen + 1 || i >= len || text[i] != ':') return 0;
  ++i;
  if (i < len && text[i] == ' ') ++i;
  *chunk = static_cast<int>(n);
  *line = static_cast<int>(l);
  return i;
}

// Whether some frame of L's stack is at line `line` of chunk `chunk`: a position in a message is
// trusted only then (the model can write any text, not move its own frames).
bool frame_at(lua_State* L, const Sandbox::Impl* impl, int chunk, int line) {
  lua_Debug ar;
  for (int level = 0; lua_getstack(L, level, &ar) != 0; ++level) {
    if (lua_getinfo(L, "Sl", &ar) != 0 && ar.currentline == line &&
        detail::chunk_index(impl, ar.source) == chunk) {
      return true;
    }
  }
  return false;
}

// Loads a file as a text chunk under its alias, as luaL_loadfilex would (a UTF-8 BOM and a
// first line starting with '#' are skipped, the line count kept). LUA_ERRFILE when unreadable
// (impl->file_error says why): then nothing is pushed.
int load_file_chunk(lua_State* L, Sandbox::Impl* impl, const std::string& path) {
  FileText file = read_text_file(path);
  if (!file.ok()) {
    std::snprintf(impl->file_error, sizeof impl->file_error, "%s", file.message.c_str());
    return LUA_ERRFILE;
  }
  const std::string& text = file.text;
  std::size_t start = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) start = 3;
  if (start < text.size() && text[start] == '#') {
    while (start < text.size() && text[start] != '\n') ++start;  // keep the newline
  }
  std::size_t index = 0;
  for (std::size_t i = 0; i < impl->chunks.size() && index == 0; ++i) {
    if (impl->chunks[i] == path) index = i + 1;
  }
  if (index == 0) {
    impl->chunks.push_back(path);
    index = impl->chunks.size();
  }
  char name[24];
  std::snprintf(name, sizeof name, "=@%zu", index);
  return luaL_loadbufferx(L, text.data() + start, text.size() - start, name, "t");
}

void* limited_alloc(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
  auto* impl = static_cast<Sandbox::Impl*>(ud);
  const std::size_t old = ptr != nullptr ? osize : 0;
  if (nsize == 0) {
    std::free(ptr);
    impl->memory_used -= old;
    return nullptr;
  }
  if (nsize > old && impl->memory_used - old + nsize > impl->memory_limit) {
    // Lua raises "not enough memory" without calling a message handler: learn the position now,
    // from the main thread (always alive; inside a coroutine its frame is the resume).
    if (!impl->memory_hit && impl->err_chunk == 0 && impl->L != nullptr) {
      detail::record_innermost(impl->L, impl);
    }
    impl->memory_hit = true;
    return nullptr;
  }
  if (nsize > old && impl->evaluating > 0 &&
      (impl->time_hit ||
       (nsize - old >= detail::kClockedAllocation && cpu_now() > impl->cpu_deadline))) {
    // Past the CPU deadline: the allocation fails (a growth may, in Lua), the error unwinds, and
    // time_hit makes it the time limit's diagnostic; pcall cannot swallow it (limit_hit).
    if (!impl->time_hit && impl->err_chunk == 0 && impl->L != nullptr) {
      detail::record_innermost(impl->L, impl);
    }
    impl->time_hit = true;
    return nullptr;
  }
  void* p = std::realloc(ptr, nsize);
  if (p == nullptr) {
    impl->memory_hit = true;
    return nullptr;
  }
  impl->memory_used = impl->memory_used - old + nsize;
  return p;
}

// Raises the limit error when the instruction budget or the CPU time is spent; the position is
// the innermost file frame, recorded before the error unwinds.
void check_budget(lua_State* L, Sandbox::Impl* impl, bool read_clock) {
  if (impl->instructions > impl->instruction_limit) {
    impl->instruction_hit = true;
  } else if (read_clock && cpu_now() > impl->cpu_deadline) {
    impl->time_hit = true;
  }
  if (!impl->instruction_hit && !impl->time_hit) return;
  if (impl->err_chunk == 0) detail::record_innermost(L, impl);
  luaL_error(L, "%s limit exceeded", impl->time_hit ? "CPU time" : "instruction");
}

void count_hook(lua_State* L, lua_Debug* ar) {
  Sandbox::Impl* impl = impl_of(L);
  impl->instructions += kHookEvery;
  if (lua_getinfo(L, "Sl", ar) != 0) {
    if (const int n = detail::chunk_index(impl, ar->source); n > 0) {
      impl->last_chunk = n;
      impl->last_line = ar->currentline;
    }
  }
  check_budget(L, impl, true);
}

// The folder of the Lua function that called into C (for includes relative to the includer).
std::string caller_dir(lua_State* L) {
  lua_Debug ar;
  const Sandbox::Impl* impl = impl_of(L);
  for (int level = 1; lua_getstack(L, level, &ar) != 0; ++level) {
    lua_getinfo(L, "S", &ar);
    if (const int n = detail::chunk_index(impl, ar.source); n > 0) {
      return fs::path(impl->chunks[static_cast<std::size_t>(n - 1)]).parent_path().string();
    }
  }
  return "";
}

}  // namespace

namespace detail {

Sandbox::Impl* impl_of(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kImplKey);
  auto* impl = static_cast<Sandbox::Impl*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return impl;
}

bool limit_hit(const Sandbox::Impl* impl) {
  return impl->instruction_hit || impl->memory_hit || impl->time_hit;
}

int chunk_index(const Sandbox::Impl* impl, const char* source) {
  if (source == nullptr || impl == nullptr || source[0] != '=') return 0;
  const std::string_view name(source + 1);
  std::size_t len = 0;
  const std::size_t n = alias_at(name, 0, &len);
  if (n == 0 || len != name.size() || n > impl->chunks.size()) return 0;
  return static_cast<int>(n);
}

void record_innermost(lua_State* L, Sandbox::Impl* impl) {
  lua_Debug ar;
  for (int level = 0; lua_getstack(L, level, &ar) != 0; ++level) {
    if (lua_getinfo(L, "Sl", &ar) == 0 || ar.currentline <= 0) continue;
    if (const int n = chunk_index(impl, ar.source); n > 0) {
      impl->err_chunk = n;
      impl->err_line = ar.currentline;
      return;
    }
  }
}

void charge(lua_State* L, std::uint64_t instructions) {
  Sandbox::Impl* impl = impl_of(L);
  impl->instructions = instructions > UINT64_MAX - impl->instructions
                           ? UINT64_MAX
                           : impl->instructions + instructions;
  // Reading the CPU clock is a system call: only for big charges and every 64th small one.
  check_budget(L, impl, instructions >= 4096 || (++impl->charges & 63u) == 0);
}

}  // namespace detail

// include "file.lua": runs a file relative to the including file, below the roots, and returns
// what the file returns.
// Lua raises errors with longjmp, which skips C++ destructors: the C functions below keep every
// std::string in an inner scope that ends before anything that may raise.
struct SandboxAccess {
  static int include(lua_State* L) {
    Sandbox::Impl* impl = impl_of(L);
    Sandbox* sb = impl->self;
    std::size_t rel_len = 0;
    const char* rel = luaL_checklstring(L, 1, &rel_len);
    char error[768] = {0};
    const int top = lua_gettop(L);
    int st = LUA_OK;
    {
      // The same confinement as every other file a model names (itasc/core/files.hpp).
      const FileRef ref =
          resolve_model_file(std::string_view(rel, rel_len), caller_dir(L), sb->scope_);
      if (!ref.ok()) {
        impl->include_status = ref.status == FileStatus::Outside ? RunStatus::IncludeOutsideRoot
                                                                 : RunStatus::FileNotFound;
        if (ref.status == FileStatus::Outside) {
          std::snprintf(error, sizeof error,
                        "include of '%s' outside the model's folder is not allowed", rel);
        } else if (ref.status == FileStatus::NotFound) {
          std::snprintf(error, sizeof error, "cannot include '%s': no such file", ref.path.c_str());
        } else {
          std::snprintf(error, sizeof error, "cannot include: %s", ref.message.c_str());
        }
      } else if (impl->include_depth >= sb->limits_.max_include_depth) {
        std::snprintf(error, sizeof error,
                      "includes nested deeper than %d (does '%s' include itself?)",
                      sb->limits_.max_include_depth, rel);
      } else {
        st = load_file_chunk(L, impl, ref.path);
        if (st == LUA_ERRFILE) {
          impl->include_status = RunStatus::FileNotFound;
          std::snprintf(error, sizeof error, "cannot include: %s", impl->file_error);
        } else if (st == LUA_OK) {
          sb->loaded_.push_back(ref.path);
        }
      }
    }
    if (error[0] != '\0') return luaL_error(L, "%s", error);
    if (st != LUA_OK) {
      // A syntax error in the included file: Lua's parser wrote its position (the chunk was
      // never run, so no frame is there to check it against).
      if (st == LUA_ERRSYNTAX) {
        impl->include_status = RunStatus::SyntaxError;
        std::size_t len = 0;
        const char* msg = lua_tolstring(L, -1, &len);
        int chunk = 0, line = 0;
        if (msg != nullptr && position_prefix(msg, len, &chunk, &line) > 0) {
          impl->err_chunk = chunk;
          impl->err_line = line;
        }
      }
      return lua_error(L);
    }
    ++impl->include_depth;
    lua_callk(L, 0, LUA_MULTRET, 0, nullptr);
    --impl->include_depth;
    return lua_gettop(L) - top;
  }
};

Sandbox::Sandbox(std::string root_dir, SandboxLimits limits) : limits_(limits), impl_(new Impl) {
  impl_->self = this;
  impl_->memory_limit = limits_.max_memory_bytes;
  impl_->instruction_limit = limits_.max_instructions;
  L_ = lua_newstate(limited_alloc, impl_);
  impl_->L = L_;
  lua_pushlightuserdata(L_, impl_);
  lua_setfield(L_, LUA_REGISTRYINDEX, kImplKey);

  // Only the pure libraries; package, io, os and debug are never opened.
  static const luaL_Reg libs[] = {
      {LUA_GNAME, luaopen_base},        {LUA_TABLIBNAME, luaopen_table},
      {LUA_STRLIBNAME, luaopen_string}, {LUA_MATHLIBNAME, luaopen_math},
      {LUA_UTF8LIBNAME, luaopen_utf8},  {LUA_COLIBNAME, luaopen_coroutine}};
  for (const luaL_Reg& lib : libs) {
    luaL_requiref(L_, lib.name, lib.func, 1);
    lua_pop(L_, 1);
  }
  detail::install_guarded_library(L_);
  lua_register(L_, "include", SandboxAccess::include);
  lua_sethook(L_, count_hook, LUA_MASKCOUNT, kHookEvery);
  reset_budget();
  add_root(std::move(root_dir));
}

Sandbox::~Sandbox() {
  if (L_ != nullptr) lua_close(L_);
  delete impl_;
}

void Sandbox::add_root(std::string dir) { scope_.add_root(dir); }

void Sandbox::reset_budget() {
  impl_->instructions = 0;
  impl_->instruction_hit = false;
  impl_->memory_hit = false;
  impl_->time_hit = false;
  impl_->cpu_deadline = cpu_now() + limits_.max_cpu_seconds;
  impl_->printed = 0;
  impl_->include_status = RunStatus::Ok;
  impl_->include_depth = 0;
  impl_->last_chunk = 0;
  impl_->last_line = 0;
  impl_->err_chunk = 0;
  impl_->err_line = 0;
  impl_->err_type = -1;
}

RunStatus Sandbox::limit_status() const {
  if (impl_->instruction_hit) return RunStatus::InstructionLimit;
  if (impl_->time_hit) return RunStatus::TimeLimit;
  if (impl_->memory_hit) return RunStatus::MemoryLimit;
  if (impl_->include_status != RunStatus::Ok) return impl_->include_status;
  return RunStatus::Ok;
}

void note_error_position(lua_State* co) {
  Sandbox::Impl* impl = impl_of(co);
  if (impl == nullptr || impl->err_chunk != 0) return;
  std::size_t len = 0;
  const char* msg = lua_type(co, -1) == LUA_TSTRING ? lua_tolstring(co, -1, &len) : nullptr;
  int chunk = 0, line = 0;
  if (msg != nullptr && position_prefix(msg, len, &chunk, &line) > 0 &&
      frame_at(co, impl, chunk, line)) {
    impl->err_chunk = chunk;
    impl->err_line = line;
    return;
  }
  detail::record_innermost(co, impl);
}

namespace {

// The message handler of every protected run: records where the error happened (from the
// stack) and drops the position Lua wrote in front of the message, once checked against the
// stack. Objects that are no message are kept out: their __tostring is the model's code.
int message_handler(lua_State* L) {
  Sandbox::Impl* impl = impl_of(L);
  if (lua_type(L, 1) == LUA_TNUMBER) lua_tolstring(L, 1, nullptr);  // a number is a message
  if (lua_type(L, 1) != LUA_TSTRING) {
    impl->err_type = lua_type(L, 1);
    if (impl->err_chunk == 0) detail::record_innermost(L, impl);
    lua_pushliteral(L, "");
    return 1;
  }
  std::size_t len = 0;
  const char* msg = lua_tolstring(L, 1, &len);
  int chunk = 0, line = 0;
  const std::size_t prefix = position_prefix(msg, len, &chunk, &line);
  if (impl->err_chunk == 0) {
    if (prefix > 0 && frame_at(L, impl, chunk, line)) {
      impl->err_chunk = chunk;
      impl->err_line = line;
    } else {
      detail::record_innermost(L, impl);
    }
  }
  if (prefix > 0 && impl->err_chunk == chunk && impl->err_line == line) {
    lua_pushlstring(L, msg + prefix, len - prefix);
  } else {
    lua_pushvalue(L, 1);
  }
  return 1;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}

}  // namespace

RunStatus Sandbox::report_error(int status, const std::string& what, Diagnostics& diags) {
  std::string message = lua_type(L_, -1) == LUA_TSTRING ? lua_tostring(L_, -1) : "";
  lua_pop(L_, 1);
  SourceRegion where;
  if (impl_->err_chunk > 0 && static_cast<std::size_t>(impl_->err_chunk) <= impl_->chunks.size()) {
    where = {impl_->chunks[static_cast<std::size_t>(impl_->err_chunk - 1)], impl_->err_line, 0};
  } else if (status == LUA_ERRSYNTAX) {
    // Straight from the parser of a file the sandbox loaded: its position is Lua's own.
    int chunk = 0, line = 0;
    const std::size_t prefix = position_prefix(message.data(), message.size(), &chunk, &line);
    if (prefix > 0 && static_cast<std::size_t>(chunk) <= impl_->chunks.size()) {
      where = {impl_->chunks[static_cast<std::size_t>(chunk - 1)], line, 0};
      message.erase(0, prefix);
    }
  }
  message = map_chunk_names(L_, message);
  RunStatus rs = RunStatus::RuntimeError;
  std::string help;
  const auto fallback_position = [&] {
    if (where.known()) return;
    if (impl_->last_chunk > 0) {
      where = {impl_->chunks[static_cast<std::size_t>(impl_->last_chunk - 1)], impl_->last_line, 0};
    } else if (!impl_->current_file.empty()) {
      where = {impl_->current_file, 0, 0};
    }
  };
  if (impl_->instruction_hit) {
    rs = RunStatus::InstructionLimit;
    message = "instruction limit of " + std::to_string(limits_.max_instructions) +
              " exceeded (an endless loop?)";
    help =
        "a model needs far fewer instructions; if this one really needs more, raise the limit "
        "with --max-instructions";
    fallback_position();
  } else if (impl_->time_hit) {
    rs = RunStatus::TimeLimit;
    message = "CPU time limit of " + seconds_text(limits_.max_cpu_seconds) +
              " exceeded (an endless loop?)";
    help =
        "a model evaluates in milliseconds: look for a loop without end, or string or table "
        "work that grows on every turn";
    fallback_position();
  } else if (impl_->memory_hit || status == LUA_ERRMEM) {
    rs = RunStatus::MemoryLimit;
    message = "memory limit of " + std::to_string(limits_.max_memory_bytes >> 20) + " MiB exceeded";
    fallback_position();
    help =
        "a recursion or a table that grows without end? If the model really needs more, "
        "raise the limit with --max-memory";
  } else if (status == LUA_ERRSYNTAX || impl_->include_status == RunStatus::SyntaxError) {
    rs = RunStatus::SyntaxError;
    message = "syntax error: " + message;
  } else if (impl_->include_status != RunStatus::Ok) {
    rs = impl_->include_status;
  } else if (impl_->err_type >= 0) {
    message = std::string("error raised with a ") + lua_typename(L_, impl_->err_type) +
              " value instead of a message";
    help = "raise errors with error(\"what went wrong\")";
  } else if (status == LUA_ERRERR) {
    message = "error in an error handler: " + message;
  } else if (message.find("stack overflow") != std::string::npos) {
    help = "a recursion without end?";
  }
  diags.add({Severity::Error, what, std::move(message), std::move(where), std::move(help)});
  return rs;
}

RunStatus Sandbox::run_file(const std::string& path, int nresults, Diagnostics& diags,
                            const std::string& what) {
  reset_budget();
  const FileRef ref = resolve_model_file(path, "", scope_);
  if (ref.status == FileStatus::Outside) {
    diags.error(what, "file '" + path + "' is outside the sandbox's folders", {path, 0, 0});
    return RunStatus::IncludeOutsideRoot;
  }
  const int st = load_file_chunk(L_, impl_, path);
  if (st == LUA_ERRFILE) {
    diags.error(what,
                ref.status == FileStatus::NotFound ? "cannot read file '" + path + "'"
                                                   : std::string(impl_->file_error),
                {path, 0, 0});
    return RunStatus::FileNotFound;
  }
  if (st != LUA_OK) return report_error(st, what, diags);
  loaded_.push_back(path);
  impl_->current_file = path;
  const RunStatus rs = call_protected(0, nresults, what, diags);
  impl_->current_file.clear();
  return rs;
}

RunStatus Sandbox::call_protected(int nargs, int nresults, const std::string& what,
                                  Diagnostics& diags) {
  reset_budget();
  const int base = lua_gettop(L_) - nargs;  // the function's slot
  lua_pushcfunction(L_, message_handler);
  lua_insert(L_, base);
  ++impl_->evaluating;
  const int st = lua_pcall(L_, nargs, nresults, base);
  --impl_->evaluating;
  lua_remove(L_, base);
  if (st == LUA_OK) return RunStatus::Ok;
  return report_error(st, what, diags);
}

std::string_view chunk_file(lua_State* L, const char* source) {
  const Sandbox::Impl* impl = impl_of(L);
  if (const int n = detail::chunk_index(impl, source); n > 0) {
    return impl->chunks[static_cast<std::size_t>(n - 1)];
  }
  return {};
}

std::string map_chunk_names(lua_State* L, std::string_view text) {
  const Sandbox::Impl* impl = impl_of(L);
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    std::size_t len = 0;
    const std::size_t n = alias_at(text, i, &len);
    // "@3:12:" and "<@3:12>" as Lua writes positions; never part of a word ("a@3:").
    const bool starts = i == 0 || !std::isalnum(static_cast<unsigned char>(text[i - 1]));
    if (n > 0 && n <= impl->chunks.size() && starts && i + len < text.size() &&
        text[i + len] == ':') {
      out += impl->chunks[n - 1];
      i += len;
      continue;
    }
    out += text[i++];
  }
  return out;
}

}  // namespace itasc::dsl
