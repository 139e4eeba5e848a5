#include "itasc/dsl/sandbox.hpp"

#include <lua.hpp>

#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace itasc::dsl {

namespace fs = std::filesystem;

std::string_view run_status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Ok: return "ok";
    case RunStatus::SyntaxError: return "syntax error";
    case RunStatus::RuntimeError: return "runtime error";
    case RunStatus::InstructionLimit: return "instruction limit";
    case RunStatus::MemoryLimit: return "memory limit";
    case RunStatus::FileNotFound: return "file not found";
    case RunStatus::IncludeOutsideRoot: return "include outside the model folder";
  }
  return "?";
}

struct Sandbox::Impl {
  Sandbox* self = nullptr;
  std::size_t memory_used = 0;
  std::size_t memory_limit = 0;
  bool memory_hit = false;
  std::uint64_t instructions = 0;
  std::uint64_t instruction_limit = 0;
  bool instruction_hit = false;
  int include_depth = 0;
  // Where the script was at the last budget check: a memory error unwinds without a message
  // handler, so this is the only place that knows where it happened.
  char last_source[256] = {0};
  int last_line = 0;
  std::string current_file;  // the file run_file is running, for errors without a position
  // Set by `include` before it raises, so the run knows the failure was not the script's.
  RunStatus include_status = RunStatus::Ok;
  // Files are loaded as chunks named "=@<n>" (chunks[n - 1] is the file): Lua cuts chunk names
  // longer than LUA_IDSIZE in messages and tracebacks, a short alias never is, and is mapped
  // back to the full path wherever Lua's positions become diagnostics.
  std::vector<std::string> chunks;
};

namespace {

constexpr int kHookEvery = 1000;  // instructions between budget checks
const char* const kImplKey = "itasc.sandbox";

Sandbox::Impl* impl_of(lua_State* L) {
  lua_getfield(L, LUA_REGISTRYINDEX, kImplKey);
  auto* impl = static_cast<Sandbox::Impl*>(lua_touserdata(L, -1));
  lua_pop(L, 1);
  return impl;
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

// The file of a chunk from lua_Debug::source, or nullptr (no heap use: called from the hook).
const std::string* file_of_source(const Sandbox::Impl* impl, const char* source) {
  if (source == nullptr || impl == nullptr || source[0] != '=') return nullptr;
  const std::string_view name(source + 1);
  std::size_t len = 0;
  const std::size_t n = alias_at(name, 0, &len);
  if (n == 0 || len != name.size() || n > impl->chunks.size()) return nullptr;
  return &impl->chunks[n - 1];
}

// Loads a file as a text chunk under its alias, as luaL_loadfilex would (a UTF-8 BOM and a
// first line starting with '#' are skipped, the line count kept). LUA_ERRFILE when unreadable:
// then nothing is pushed.
int load_file_chunk(lua_State* L, Sandbox::Impl* impl, const std::string& path) {
  std::string text;
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) return LUA_ERRFILE;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) return LUA_ERRFILE;
  }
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
    impl->memory_hit = true;
    return nullptr;  // Lua raises "not enough memory"
  }
  void* p = std::realloc(ptr, nsize);
  if (p == nullptr) {
    impl->memory_hit = true;
    return nullptr;
  }
  impl->memory_used = impl->memory_used - old + nsize;
  return p;
}

void count_hook(lua_State* L, lua_Debug* ar) {
  Sandbox::Impl* impl = impl_of(L);
  impl->instructions += kHookEvery;
  if (lua_getinfo(L, "Sl", ar) != 0) {
    if (const std::string* file = file_of_source(impl, ar->source)) {
      std::snprintf(impl->last_source, sizeof impl->last_source, "%s", file->c_str());
      impl->last_line = ar->currentline;
    }
  }
  if (impl->instructions > impl->instruction_limit) {
    impl->instruction_hit = true;
    luaL_error(L, "instruction limit of %I exceeded", static_cast<lua_Integer>(impl->instruction_limit));
  }
}

bool limit_hit(const Sandbox::Impl* impl) { return impl->instruction_hit || impl->memory_hit; }

// pcall/xpcall that cannot swallow a limit: once the budget or the memory is exhausted the error
// keeps propagating up to the host, so `while true do pcall(f) end` still ends.
int finish_pcall(lua_State* L, int status, lua_KContext extra) {
  if (status != LUA_OK && status != LUA_YIELD) {
    if (limit_hit(impl_of(L))) return lua_error(L);
    lua_pushboolean(L, 0);
    lua_pushvalue(L, -2);
    return 2;
  }
  return lua_gettop(L) - static_cast<int>(extra);
}

int safe_pcall(lua_State* L) {
  luaL_checkany(L, 1);
  lua_pushboolean(L, 1);
  lua_insert(L, 1);
  const int status = lua_pcallk(L, lua_gettop(L) - 2, LUA_MULTRET, 0, 0, finish_pcall);
  return finish_pcall(L, status, 0);
}

int safe_xpcall(lua_State* L) {
  const int n = lua_gettop(L);
  luaL_checktype(L, 2, LUA_TFUNCTION);
  lua_pushboolean(L, 1);
  lua_pushvalue(L, 1);
  lua_rotate(L, 3, 2);  // f, handler, true, f, args... -> handler at 2
  const int status = lua_pcallk(L, n - 2, LUA_MULTRET, 2, 2, finish_pcall);
  return finish_pcall(L, status, 2);
}

// load() for text chunks only, in the sandbox's globals.
int safe_load(lua_State* L) {
  std::size_t len = 0;
  const char* chunk = luaL_checklstring(L, 1, &len);
  const char* name = luaL_optstring(L, 2, "=(load)");
  // A name of its own choosing may not pose as one of the model's files (or their aliases).
  if (name[0] == '@' || (name[0] == '=' && name[1] == '@')) name = "=(load)";
  const char* mode = luaL_optstring(L, 3, "t");
  if (std::string_view(mode).find('b') != std::string_view::npos ||
      (len > 0 && chunk[0] == LUA_SIGNATURE[0])) {
    luaL_pushfail(L);
    lua_pushstring(L, "binary chunks are not allowed in a model");
    return 2;
  }
  if (luaL_loadbufferx(L, chunk, len, name, "t") != LUA_OK) {
    luaL_pushfail(L);
    lua_insert(L, -2);
    return 2;
  }
  if (!lua_isnone(L, 4)) {
    lua_pushvalue(L, 4);
    if (lua_setupvalue(L, -2, 1) == nullptr) lua_pop(L, 1);
  }
  return 1;
}

int forbidden(lua_State* L) {
  return luaL_error(L, "%s is not available in a model: models run in a sandbox (use include 'file.lua' "
                       "to split a model over files)",
                    lua_tostring(L, lua_upvalueindex(1)));
}

int forbidden_library(lua_State* L) {
  const char* lib = lua_tostring(L, lua_upvalueindex(1));
  if (lua_type(L, 2) == LUA_TSTRING) {
    return luaL_error(L, "%s.%s is not available in a model: models run in a sandbox without os, io, "
                         "debug and package", lib, lua_tostring(L, 2));
  }
  return luaL_error(L, "%s is not available in a model: models run in a sandbox without os, io, "
                       "debug and package", lib);
}

int print_to_stderr(lua_State* L) {
  const int n = lua_gettop(L);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int i = 1; i <= n; ++i) {
    if (i > 1) luaL_addchar(&b, '\t');
    luaL_tolstring(L, i, nullptr);
    luaL_addvalue(&b);
  }
  luaL_pushresult(&b);
  std::fprintf(stderr, "%s\n", lua_tostring(L, -1));
  return 0;
}

// The folder of the Lua function that called into C (for includes relative to the includer).
std::string caller_dir(lua_State* L) {
  lua_Debug ar;
  for (int level = 1; lua_getstack(L, level, &ar) != 0; ++level) {
    lua_getinfo(L, "S", &ar);
    if (const std::string* file = file_of_source(impl_of(L), ar.source)) {
      return fs::path(*file).parent_path().string();
    }
  }
  return "";
}

bool below_root(const std::string& canonical, const std::vector<std::string>& roots) {
  for (const std::string& r : roots) {
    if (canonical == r) return true;
    if (canonical.size() > r.size() && canonical.compare(0, r.size(), r) == 0 &&
        (r.back() == '/' || canonical[r.size()] == '/')) {
      return true;
    }
  }
  return false;
}

std::string canonical_or_lexical(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) return fs::absolute(p).lexically_normal().string();
  return c.string();
}

}  // namespace

// include "file.lua": runs a file relative to the including file, below the roots, and returns
// what the file returns.
// Lua raises errors with longjmp, which skips C++ destructors: the C functions below keep every
// std::string in an inner scope that ends before anything that may raise.
struct SandboxAccess {
  static int include(lua_State* L) {
    Sandbox::Impl* impl = impl_of(L);
    Sandbox* sb = impl->self;
    const char* rel = luaL_checkstring(L, 1);
    char error[768] = {0};
    const int top = lua_gettop(L);
    int st = LUA_OK;
    {
      std::string target = rel;
      if (std::string_view(target).substr(0, 7) == "file://") target = target.substr(7);
      fs::path p(target);
      if (p.is_relative()) p = fs::path(caller_dir(L)) / p;
      const std::string shown = p.lexically_normal().string();
      if (!below_root(canonical_or_lexical(shown), sb->roots_)) {
        impl->include_status = RunStatus::IncludeOutsideRoot;
        std::snprintf(error, sizeof error,
                      "include of '%s' outside the model's folder is not allowed", rel);
      } else if (impl->include_depth >= sb->limits_.max_include_depth) {
        std::snprintf(error, sizeof error, "includes nested deeper than %d (does '%s' include itself?)",
                      sb->limits_.max_include_depth, rel);
      } else {
        st = load_file_chunk(L, impl, shown);
        if (st == LUA_ERRFILE) {
          impl->include_status = RunStatus::FileNotFound;
          std::snprintf(error, sizeof error, "cannot include '%s': no such file", shown.c_str());
        } else if (st == LUA_OK) {
          sb->loaded_.push_back(shown);
        }
      }
    }
    if (error[0] != '\0') return luaL_error(L, "%s", error);
    if (st != LUA_OK) {
      // A syntax error in the included file: its message has file:line already.
      if (st == LUA_ERRSYNTAX) impl->include_status = RunStatus::SyntaxError;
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
  lua_pushlightuserdata(L_, impl_);
  lua_setfield(L_, LUA_REGISTRYINDEX, kImplKey);

  // Only the pure libraries; package, io, os and debug are never opened.
  static const luaL_Reg libs[] = {{LUA_GNAME, luaopen_base},     {LUA_TABLIBNAME, luaopen_table},
                                  {LUA_STRLIBNAME, luaopen_string}, {LUA_MATHLIBNAME, luaopen_math},
                                  {LUA_UTF8LIBNAME, luaopen_utf8}, {LUA_COLIBNAME, luaopen_coroutine}};
  for (const luaL_Reg& lib : libs) {
    luaL_requiref(L_, lib.name, lib.func, 1);
    lua_pop(L_, 1);
  }
  lua_getglobal(L_, LUA_STRLIBNAME);
  lua_pushnil(L_);
  lua_setfield(L_, -2, "dump");  // no way to make binary chunks
  lua_pop(L_, 1);

  for (const char* name : {"dofile", "loadfile", "require", "collectgarbage"}) {
    lua_pushstring(L_, name);
    lua_pushcclosure(L_, forbidden, 1);
    lua_setglobal(L_, name);
  }
  // Stand-ins for the libraries a model may not use, so `os.execute(...)` says why instead of
  // "attempt to index a nil value".
  for (const char* lib : {"os", "io", "debug", "package"}) {
    lua_newtable(L_);
    lua_newtable(L_);
    for (const char* event : {"__index", "__newindex", "__call"}) {
      lua_pushstring(L_, lib);
      lua_pushcclosure(L_, forbidden_library, 1);
      lua_setfield(L_, -2, event);
    }
    lua_setmetatable(L_, -2);
    lua_setglobal(L_, lib);
  }
  lua_register(L_, "pcall", safe_pcall);
  lua_register(L_, "xpcall", safe_xpcall);
  lua_register(L_, "load", safe_load);
  lua_register(L_, "print", print_to_stderr);
  lua_register(L_, "include", SandboxAccess::include);

  lua_sethook(L_, count_hook, LUA_MASKCOUNT, kHookEvery);
  add_root(std::move(root_dir));
}

Sandbox::~Sandbox() {
  if (L_ != nullptr) lua_close(L_);
  delete impl_;
}

void Sandbox::add_root(std::string dir) {
  if (dir.empty()) dir = ".";
  roots_.push_back(canonical_or_lexical(dir));
}

void Sandbox::reset_budget() {
  impl_->instructions = 0;
  impl_->instruction_hit = false;
  impl_->memory_hit = false;
  impl_->include_status = RunStatus::Ok;
  impl_->include_depth = 0;
  impl_->last_source[0] = '\0';
  impl_->last_line = 0;
}

RunStatus Sandbox::limit_status() const {
  if (impl_->instruction_hit) return RunStatus::InstructionLimit;
  if (impl_->memory_hit) return RunStatus::MemoryLimit;
  if (impl_->include_status != RunStatus::Ok) return impl_->include_status;
  return RunStatus::Ok;
}

namespace {

// Lua messages start with "file:line:" when Lua knows where; split that off.
SourceRegion split_location(std::string& message) {
  for (std::size_t colon = message.find(':'); colon != std::string::npos;
       colon = message.find(':', colon + 1)) {
    std::size_t i = colon + 1;
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i]))) ++i;
    int line = 0;
    // from_chars, not stoi: a line number too large for an int is text, not an exception.
    const auto [end, ec] = std::from_chars(message.data() + colon + 1, message.data() + i, line);
    if (i > colon + 1 && i < message.size() && message[i] == ':' && ec == std::errc() &&
        end == message.data() + i) {
      SourceRegion where{message.substr(0, colon), line, 0};
      std::size_t rest = i + 1;
      while (rest < message.size() && message[rest] == ' ') ++rest;
      message = message.substr(rest);
      return where;
    }
  }
  return {};
}

// Adds the position of the innermost Lua frame to messages raised from C without one.
int message_handler(lua_State* L) {
  if (lua_type(L, 1) != LUA_TSTRING) {
    luaL_tolstring(L, 1, nullptr);
    return 1;
  }
  bool located = false;
  {
    std::string probe = lua_tostring(L, 1);
    located = split_location(probe).known();
  }
  if (located) return 1;
  lua_Debug ar;
  for (int level = 1; lua_getstack(L, level, &ar) != 0; ++level) {
    lua_getinfo(L, "Sl", &ar);
    if (ar.currentline > 0 && file_of_source(impl_of(L), ar.source) != nullptr) {
      lua_pushfstring(L, "%s:%d: %s", ar.source + 1, ar.currentline, lua_tostring(L, 1));
      return 1;
    }
  }
  return 1;
}

}  // namespace

RunStatus Sandbox::report_error(int status, const std::string& what, Diagnostics& diags) {
  std::string message = lua_type(L_, -1) == LUA_TSTRING ? lua_tostring(L_, -1) : "(error object is not a string)";
  lua_pop(L_, 1);
  message = map_chunk_names(L_, message);
  SourceRegion where = split_location(message);
  RunStatus rs = RunStatus::RuntimeError;
  std::string help;
  if (impl_->instruction_hit) {
    rs = RunStatus::InstructionLimit;
    message = "instruction limit of " + std::to_string(limits_.max_instructions) +
              " exceeded (an endless loop?)";
    help = "a model needs far fewer instructions; if this one really needs more, raise the limit "
           "with --max-instructions";
  } else if (impl_->memory_hit || status == LUA_ERRMEM) {
    rs = RunStatus::MemoryLimit;
    message = "memory limit of " + std::to_string(limits_.max_memory_bytes >> 20) +
              " MiB exceeded";
    if (!where.known() && impl_->last_source[0] != '\0') {
      where = {impl_->last_source, impl_->last_line, 0};
    } else if (!where.known() && !impl_->current_file.empty()) {
      where = {impl_->current_file, 0, 0};
    }
    help = "a recursion or a table that grows without end? If the model really needs more, "
           "raise the limit with --max-memory";
  } else if (status == LUA_ERRSYNTAX || impl_->include_status == RunStatus::SyntaxError) {
    rs = RunStatus::SyntaxError;
    message = "syntax error: " + message;
  } else if (impl_->include_status != RunStatus::Ok) {
    rs = impl_->include_status;
  } else if (message.find("stack overflow") != std::string::npos) {
    help = "a recursion without end?";
  }
  diags.add({Severity::Error, what, std::move(message), std::move(where), std::move(help)});
  return rs;
}

RunStatus Sandbox::run_file(const std::string& path, int nresults, Diagnostics& diags,
                            const std::string& what) {
  reset_budget();
  if (!below_root(canonical_or_lexical(path), roots_)) {
    diags.error(what, "file '" + path + "' is outside the sandbox's folders", {path, 0, 0});
    return RunStatus::IncludeOutsideRoot;
  }
  const int st = load_file_chunk(L_, impl_, path);
  if (st == LUA_ERRFILE) {
    diags.error(what, "cannot read file '" + path + "'", {path, 0, 0});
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
  const int st = lua_pcall(L_, nargs, nresults, base);
  lua_remove(L_, base);
  if (st == LUA_OK) return RunStatus::Ok;
  return report_error(st, what, diags);
}

std::string_view chunk_file(lua_State* L, const char* source) {
  if (const std::string* file = file_of_source(impl_of(L), source)) return *file;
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
