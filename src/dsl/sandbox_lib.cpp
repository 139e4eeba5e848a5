// The standard library as a model sees it. Lua's own functions run in C, where no instruction
// hook fires: each one that can do unbounded work (string.rep of an empty string a billion
// times, a backtracking pattern, table.move over 2^50 slots) charges its work to the budget first
// or is refused; finalizers, which run with hooks off, are not available at all; pcall, xpcall
// and coroutine.resume cannot swallow a limit.
#include <lua.hpp>

#include <cstdio>
#include <cstring>
#include <string_view>

#include "sandbox_impl.hpp"

namespace itasc::dsl::detail {
namespace {

// What one instruction's worth of C work is (a few nanoseconds): bytes of a string copied or
// scanned, or slots of a table. A pattern looks at each byte of its subject at least once, at
// the cost of an instruction or more.
constexpr std::uint64_t kBytesPerInstruction = 8;
constexpr std::uint64_t kSlotsPerInstruction = 1;
// The worst case a pattern may have (steps of Lua's backtracking matcher).
constexpr std::uint64_t kMaxPatternSteps = 100'000'000;
// What print may write per evaluation (the model's output goes to stderr).
constexpr std::size_t kMaxPrintBytes = 64 * 1024;

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > UINT64_MAX / a) return UINT64_MAX;
  return a * b;
}

// pcall/xpcall that cannot swallow a limit: once the budget, the time or the memory is spent
// the error keeps propagating up to the host, so `while true do pcall(f) end` still ends.
int finish_pcall(lua_State* L, int status, lua_KContext extra) {
  if (status != LUA_OK && status != LUA_YIELD) {
    Sandbox::Impl* impl = impl_of(L);
    if (limit_hit(impl)) return lua_error(L);
    // The model handled it: the next error has a position of its own.
    impl->err_chunk = 0;
    impl->err_line = 0;
    impl->err_type = -1;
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

// The model's message handler, run only while no limit is hit: a handler that loops is stopped
// by the budget like any code, and is not called again for the limit's own error.
int guarded_handler(lua_State* L) {
  if (limit_hit(impl_of(L))) return 1;
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, 1);
  return 1;
}

int safe_xpcall(lua_State* L) {
  const int n = lua_gettop(L);
  luaL_checktype(L, 2, LUA_TFUNCTION);
  lua_pushvalue(L, 2);
  lua_pushcclosure(L, guarded_handler, 1);
  lua_replace(L, 2);
  lua_pushboolean(L, 1);
  lua_pushvalue(L, 1);
  lua_rotate(L, 3, 2);  // f, handler, true, f, args... -> handler at 2
  const int status = lua_pcallk(L, n - 2, LUA_MULTRET, 2, 2, finish_pcall);
  return finish_pcall(L, status, 2);
}

// coroutine.resume, which would return a limit's error as a value.
int safe_resume(lua_State* L) {
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  if (lua_toboolean(L, 1) == 0 && limit_hit(impl_of(L))) {
    lua_settop(L, 2);
    return lua_error(L);
  }
  return lua_gettop(L);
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
  charge(L, len / kBytesPerInstruction);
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

const char* const kModelMetatables = "itasc.model_metatables";  // weak set

// setmetatable without finalizers: Lua runs __gc with hooks off, where no budget can stop it.
int safe_setmetatable(lua_State* L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  const int t = lua_type(L, 2);
  luaL_argexpected(L, t == LUA_TNIL || t == LUA_TTABLE, 2, "nil or table");
  if (t == LUA_TTABLE) {
    lua_pushliteral(L, "__gc");
    if (lua_rawget(L, 2) != LUA_TNIL) {
      return luaL_error(L,
                        "finalizers (__gc) are not available in a model: they would run outside "
                        "the sandbox's limits");
    }
    lua_pop(L, 1);
  }
  lua_pushvalue(L, lua_upvalueindex(1));  // the original setmetatable
  lua_pushvalue(L, 1);
  lua_pushvalue(L, 2);
  lua_call(L, 2, 1);
  if (t == LUA_TTABLE) {
    lua_getfield(L, LUA_REGISTRYINDEX, kModelMetatables);
    lua_pushvalue(L, 2);
    lua_pushboolean(L, 1);
    lua_rawset(L, -3);
    lua_pop(L, 1);
  }
  return 1;
}

// getmetatable for the metatables the model set; the host's and the string metatable stay
// out of reach (a __gc added there would run when the host makes its next object).
int safe_getmetatable(lua_State* L) {
  luaL_checkany(L, 1);
  if (lua_getmetatable(L, 1) == 0) {
    lua_pushnil(L);
    return 1;
  }
  lua_getfield(L, LUA_REGISTRYINDEX, kModelMetatables);
  lua_pushvalue(L, -2);
  const bool mine = lua_rawget(L, -2) != LUA_TNIL;
  if (!mine) {
    lua_pushnil(L);
    return 1;
  }
  lua_settop(L, 1);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original: honours __metatable
  lua_insert(L, 1);
  lua_call(L, 1, 1);
  return 1;
}

// Escapes what a terminal would act on: control characters and the model's bytes stay visible.
int print_to_stderr(lua_State* L) {
  Sandbox::Impl* impl = impl_of(L);
  const int n = lua_gettop(L);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (int i = 1; i <= n; ++i) {
    if (i > 1) luaL_addchar(&b, '\t');
    luaL_tolstring(L, i, nullptr);
    luaL_addvalue(&b);
  }
  luaL_pushresult(&b);
  std::size_t len = 0;
  const char* s = lua_tolstring(L, -1, &len);
  charge(L, len / kBytesPerInstruction);
  if (impl->printed >= kMaxPrintBytes) return 0;
  luaL_Buffer out;
  luaL_buffinit(L, &out);
  for (std::size_t i = 0; i < len && impl->printed < kMaxPrintBytes; ++i, ++impl->printed) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 && c != '\t' && c != '\n') {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", c);
      luaL_addstring(&out, esc);
    } else if (c == 0x7f) {
      luaL_addstring(&out, "\\x7f");
    } else {
      luaL_addchar(&out, static_cast<char>(c));
    }
  }
  if (impl->printed >= kMaxPrintBytes) {
    luaL_addstring(&out, "\n[print: the model's output is cut at 64 KiB]");
  }
  luaL_addchar(&out, '\n');
  luaL_pushresult(&out);
  std::fwrite(lua_tostring(L, -1), 1, lua_rawlen(L, -1), stderr);
  return 0;
}

int forbidden(lua_State* L) {
  return luaL_error(
      L,
      "%s is not available in a model: models run in a sandbox (use include 'file.lua' "
      "to split a model over files)",
      lua_tostring(L, lua_upvalueindex(1)));
}

int forbidden_library(lua_State* L) {
  const char* lib = lua_tostring(L, lua_upvalueindex(1));
  if (lua_type(L, 2) == LUA_TSTRING) {
    return luaL_error(L,
                      "%s.%s is not available in a model: models run in a sandbox without os, io, "
                      "debug and package",
                      lib, lua_tostring(L, 2));
  }
  return luaL_error(L,
                    "%s is not available in a model: models run in a sandbox without os, io, "
                    "debug and package",
                    lib);
}

// ---- work done in C ------------------------------------------------------------------------

std::uint64_t string_arg_bytes(lua_State* L, int idx) {
  return lua_type(L, idx) == LUA_TSTRING ? lua_rawlen(L, idx) : 0;
}

// Calls the original function (upvalue 1) with the arguments, after charging `cost`.
int call_original(lua_State* L, std::uint64_t cost) {
  charge(L, cost);
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  return lua_gettop(L);
}

// string.*, utf8.*: linear in their string arguments.
int charged_by_strings(lua_State* L) {
  std::uint64_t bytes = 0;
  for (int i = 1; i <= lua_gettop(L); ++i) bytes += string_arg_bytes(L, i);
  return call_original(L, 1 + bytes / kBytesPerInstruction);
}

// string.rep: `string.rep("", 1e18)` loops in C without producing a byte.
int guarded_rep(lua_State* L) {
  std::size_t l = 0, lsep = 0;
  luaL_checklstring(L, 1, &l);
  const lua_Integer n = luaL_checkinteger(L, 2);
  luaL_optlstring(L, 3, "", &lsep);
  if (n <= 0 || (l == 0 && lsep == 0)) {
    lua_pushliteral(L, "");
    return 1;
  }
  Sandbox::Impl* impl = impl_of(L);
  const std::uint64_t total = saturating_mul(static_cast<std::uint64_t>(n), l + lsep);
  if (total > impl->memory_limit) {
    // What the allocation would end in, said before it is tried, with the line.
    impl->memory_hit = true;
    record_innermost(L, impl);
    return luaL_error(L, "not enough memory");
  }
  return call_original(L, 1 + total / kBytesPerInstruction);
}

// The worst case of Lua's backtracking matcher for `pattern` on `n` bytes: every start, times
// every length each repetition (*, +, -) may try, twice for each `?`, a scan for %b and
// back-references. A bound, not a guess: real patterns rarely come near it.
std::uint64_t pattern_steps(std::string_view p, std::uint64_t n) {
  std::uint64_t steps = 1;
  std::size_t i = 0;
  const bool anchored = !p.empty() && p[0] == '^';
  if (anchored) ++i;
  while (i < p.size()) {
    const char c = p[i];
    if (c == '(' || c == ')' || (c == '$' && i + 1 == p.size())) {
      ++i;
      continue;
    }
    if (c == '%' && i + 1 < p.size()) {
      const char e = p[i + 1];
      if (e == 'b') {
        steps = saturating_mul(steps, n + 1);
        i += 4;
        continue;
      }
      if (e == 'f') {
        i += 2;
        if (i < p.size() && p[i] == '[') {
          ++i;
          if (i < p.size() && p[i] == '^') ++i;
          if (i < p.size()) ++i;  // a leading ']' belongs to the set
          while (i < p.size() && p[i] != ']') i += p[i] == '%' ? 2 : 1;
          ++i;
        }
        continue;
      }
      if (e >= '0' && e <= '9') {
        steps = saturating_mul(steps, n + 1);
        i += 2;
        continue;
      }
      i += 2;
    } else if (c == '[') {
      ++i;
      if (i < p.size() && p[i] == '^') ++i;
      if (i < p.size()) ++i;
      while (i < p.size() && p[i] != ']') i += p[i] == '%' ? 2 : 1;
      ++i;
    } else {
      ++i;
    }
    if (i < p.size()) {  // a single-character class may take a repetition
      const char q = p[i];
      if (q == '*' || q == '+' || q == '-') {
        steps = saturating_mul(steps, n + 1);
        ++i;
      } else if (q == '?') {
        steps = saturating_mul(steps, 2);
        ++i;
      }
    }
  }
  return saturating_mul(steps, anchored ? 1 : n + 1);
}

bool has_specials(std::string_view p) {
  return p.find_first_of("^$*+?.([%-") != std::string_view::npos;
}

// string.find, match, gmatch, gsub: refused when the pattern's worst case is out of reach.
int guarded_pattern(lua_State* L) {
  std::size_t n = 0, plen = 0;
  luaL_checklstring(L, 1, &n);
  const char* p = luaL_checklstring(L, 2, &plen);
  const char* name = lua_tostring(L, lua_upvalueindex(2));
  const bool plain = std::strcmp(name, "find") == 0 && lua_toboolean(L, 4) != 0;
  const std::string_view pattern(p, plen);
  // Only find of plain text takes Lua's fast path (a memory search); the rest run the matcher
  // at every position.
  const bool fast = std::strcmp(name, "find") == 0 && (plain || !has_specials(pattern));
  std::uint64_t cost = 1 + (fast ? n / kBytesPerInstruction : n);
  if (!plain && has_specials(pattern)) {
    const std::uint64_t steps = pattern_steps(pattern, n);
    if (steps > kMaxPatternSteps) {
      char count[32];
      std::snprintf(count, sizeof count, steps == UINT64_MAX ? "more than 1e19" : "%.3g",
                    static_cast<double>(steps));
      return luaL_error(L,
                        "string.%s: pattern '%s' on a string of %d bytes could take %s steps to "
                        "match (a model may take at most 1e+08): use fewer repetitions (*, +, -) "
                        "or a shorter string",
                        name, plen > 60 ? "..." : p, static_cast<int>(n), count);
    }
    cost += steps / 64;
  }
  if (std::strcmp(name, "gsub") == 0) cost += string_arg_bytes(L, 3) / kBytesPerInstruction;
  return call_original(L, cost);
}

lua_Integer int_arg(lua_State* L, int idx, lua_Integer dflt) {
  return lua_isnoneornil(L, idx) ? dflt : luaL_checkinteger(L, idx);
}

std::uint64_t span(lua_Integer first, lua_Integer last) {
  if (last < first) return 0;
  return static_cast<std::uint64_t>(last) - static_cast<std::uint64_t>(first) + 1;
}

std::uint64_t table_len(lua_State* L, int idx) {
  return lua_type(L, idx) == LUA_TTABLE ? lua_rawlen(L, idx) : 0;
}

// table.move(a1, f, e, t): one step per slot, whether the slots hold anything or not.
int guarded_move(lua_State* L) {
  const lua_Integer f = luaL_checkinteger(L, 2);
  const lua_Integer e = luaL_checkinteger(L, 3);
  return call_original(L, 1 + span(f, e) / kSlotsPerInstruction);
}

// table.concat and table.unpack over i..j; insert, remove and sort over the table.
int guarded_range(lua_State* L) {
  const bool concat = lua_tointeger(L, lua_upvalueindex(2)) != 0;
  const int first = concat ? 3 : 2;
  const lua_Integer i = int_arg(L, first, 1);
  const lua_Integer j = int_arg(L, first + 1, static_cast<lua_Integer>(table_len(L, 1)));
  // concat turns numbers into text and copies it: measured at about as much CPU per slot as 30
  // instructions, so the instruction budget (not the later CPU deadline) ends a loop of them.
  const std::uint64_t per_slot = concat ? 32 : 4;
  const std::uint64_t n = span(i, j);
  // Saturating: a range of 2^63 slots must cost everything, not wrap around to nothing.
  return call_original(
      L, n > (UINT64_MAX - 1) / per_slot ? UINT64_MAX : 1 + per_slot * n / kSlotsPerInstruction);
}

int charged_by_table(lua_State* L) {
  std::uint64_t n = table_len(L, 1);
  if (std::strcmp(lua_tostring(L, lua_upvalueindex(2)), "sort") == 0) {
    std::uint64_t log = 1;
    while ((std::uint64_t{1} << log) < n && log < 63) ++log;
    n *= log;
  }
  return call_original(L, 1 + n / kSlotsPerInstruction);
}

// Replaces lib[name] by `fn` with the original as upvalue 1 and the name as upvalue 2.
void wrap(lua_State* L, int lib, const char* name, lua_CFunction fn) {
  lua_getfield(L, lib, name);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return;
  }
  lua_pushstring(L, name);
  lua_pushcclosure(L, fn, 2);
  lua_setfield(L, lib, name);
}

}  // namespace

void install_guarded_library(lua_State* L) {
  lua_newtable(L);
  lua_newtable(L);
  lua_pushliteral(L, "k");
  lua_setfield(L, -2, "__mode");
  lua_setmetatable(L, -2);
  lua_setfield(L, LUA_REGISTRYINDEX, kModelMetatables);

  lua_getglobal(L, LUA_STRLIBNAME);
  const int str = lua_gettop(L);
  lua_pushnil(L);
  lua_setfield(L, str, "dump");  // no way to make binary chunks
  for (const char* f : {"byte", "char", "format", "len", "lower", "upper", "reverse", "sub", "pack",
                        "packsize", "unpack"}) {
    wrap(L, str, f, charged_by_strings);
  }
  wrap(L, str, "rep", guarded_rep);
  for (const char* f : {"find", "match", "gmatch", "gsub"}) wrap(L, str, f, guarded_pattern);
  lua_pop(L, 1);

  lua_getglobal(L, LUA_UTF8LIBNAME);
  const int utf8 = lua_gettop(L);
  for (const char* f : {"char", "codepoint", "len", "offset", "codes"}) {
    wrap(L, utf8, f, charged_by_strings);
  }
  lua_pop(L, 1);

  lua_getglobal(L, LUA_TABLIBNAME);
  const int tab = lua_gettop(L);
  wrap(L, tab, "move", guarded_move);
  // concat(list, sep, i, j) and unpack(list, i, j): the range's arguments sit one apart.
  for (const auto& [f, shifted] : {std::pair{"concat", 1}, std::pair{"unpack", 0}}) {
    lua_getfield(L, tab, f);
    lua_pushinteger(L, shifted);
    lua_pushcclosure(L, guarded_range, 2);
    lua_setfield(L, tab, f);
  }
  for (const char* f : {"insert", "remove", "sort"}) wrap(L, tab, f, charged_by_table);
  lua_pop(L, 1);

  lua_getglobal(L, LUA_COLIBNAME);
  lua_getfield(L, -1, "resume");
  lua_pushcclosure(L, safe_resume, 1);
  lua_setfield(L, -2, "resume");
  lua_pop(L, 1);

  for (const char* name : {"dofile", "loadfile", "require", "collectgarbage"}) {
    lua_pushstring(L, name);
    lua_pushcclosure(L, forbidden, 1);
    lua_setglobal(L, name);
  }
  // Stand-ins for the libraries a model may not use, so `os.execute(...)` says why instead of
  // "attempt to index a nil value".
  for (const char* lib : {"os", "io", "debug", "package"}) {
    lua_newtable(L);
    lua_newtable(L);
    for (const char* event : {"__index", "__newindex", "__call"}) {
      lua_pushstring(L, lib);
      lua_pushcclosure(L, forbidden_library, 1);
      lua_setfield(L, -2, event);
    }
    lua_setmetatable(L, -2);
    lua_setglobal(L, lib);
  }
  lua_getglobal(L, "setmetatable");
  lua_pushcclosure(L, safe_setmetatable, 1);
  lua_setglobal(L, "setmetatable");
  lua_getglobal(L, "getmetatable");
  lua_pushcclosure(L, safe_getmetatable, 1);
  lua_setglobal(L, "getmetatable");
  lua_register(L, "pcall", safe_pcall);
  lua_register(L, "xpcall", safe_xpcall);
  lua_register(L, "load", safe_load);
  lua_register(L, "print", print_to_stderr);
}

}  // namespace itasc::dsl::detail
