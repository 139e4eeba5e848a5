// The Neovim set-up of editors/nvim, run in Lua with a stand-in for the `vim` API it uses
// (vim.filetype.add, nvim_create_autocmd, nvim_buf_get_name, vim.bo, vim.fs.dirname,
// vim.lsp.start): it starts `itasc lsp` rooted at the file's folder for Lua files and .cpf files
// (which it makes XML), and not for other XML files. Neovim runs LuaJIT; the snippet uses nothing
// that differs from the Lua 5.4 here. (The VS Code extension: vscode_extension_test.cjs.)
#include <gtest/gtest.h>
#include <lua.hpp>

#include <fstream>
#include <sstream>
#include <string>

#include "support.hpp"

namespace {

// Records what the snippet asks of Neovim; `open(file, filetype)` fires its FileType callback as
// Neovim does when a buffer gets that filetype, and returns what vim.lsp.start was given.
constexpr const char* kFakeVim = R"lua(
started = nil
local callbacks, names, types = {}, {}, {}
vim = {
  filetype = { add = function(t) cpf_type = t.extension and t.extension.cpf end },
  api = {
    nvim_create_autocmd = function(event, o)
      assert(event == 'FileType', 'expected a FileType autocommand')
      callbacks[#callbacks + 1] = o
    end,
    nvim_buf_get_name = function(buf) return names[buf] end,
  },
  bo = setmetatable({}, { __index = function(_, buf) return { filetype = types[buf] } end }),
  fs = { dirname = function(p) return (p:gsub('/[^/]*$', '')) end },
  lsp = { start = function(config) started = config end },
}
function open(file, filetype)
  started = nil
  names[1], types[1] = file, filetype
  for _, o in ipairs(callbacks) do
    local match = false
    for _, p in ipairs(type(o.pattern) == 'table' and o.pattern or { o.pattern }) do
      match = match or p == filetype
    end
    if match then o.callback({ buf = 1, file = file, match = filetype }) end
  end
  if started == nil then return 'not started' end
  return table.concat(started.cmd, ' ') .. ' @ ' .. started.root_dir .. ' (' .. started.name .. ')'
end
)lua";

class NeovimSetup : public ::testing::Test {
 protected:
  void SetUp() override {
    L_ = luaL_newstate();
    luaL_openlibs(L_);
    ASSERT_EQ(luaL_dostring(L_, kFakeVim), LUA_OK) << lua_tostring(L_, -1);
    const std::string file = std::string(itasc::testing::source_dir()) + "/editors/nvim/itasc.lua";
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    ASSERT_FALSE(s.str().empty()) << file;
    ASSERT_EQ(luaL_loadbuffer(L_, s.str().data(), s.str().size(), "@editors/nvim/itasc.lua"),
              LUA_OK)
        << lua_tostring(L_, -1);
    ASSERT_EQ(lua_pcall(L_, 0, 0, 0), LUA_OK) << lua_tostring(L_, -1);
  }
  void TearDown() override { lua_close(L_); }
  std::string open(const std::string& file, const std::string& filetype) {
    lua_getglobal(L_, "open");
    lua_pushstring(L_, file.c_str());
    lua_pushstring(L_, filetype.c_str());
    if (lua_pcall(L_, 2, 1, 0) != LUA_OK) return std::string("error: ") + lua_tostring(L_, -1);
    std::string out = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    return out;
  }
  lua_State* L_ = nullptr;
};

TEST_F(NeovimSetup, StartsItascLspForModelsAndPropertyFilesRootedAtTheirFolder) {
  lua_getglobal(L_, "cpf_type");
  EXPECT_STREQ(lua_tostring(L_, -1), "xml");  // .cpf files are XML, so the autocommand sees them
  lua_pop(L_, 1);
  EXPECT_EQ(open("/m/drawer/app.lua", "lua"), "itasc lsp @ /m/drawer (itasc)");
  EXPECT_EQ(open("/m/drawer/CC_sixDof_pff.cpf", "xml"), "itasc lsp @ /m/drawer (itasc)");
  EXPECT_EQ(open("/m/drawer/robot.urdf", "xml"), "not started");
  EXPECT_EQ(open("/m/notes.txt", "text"), "not started");
}

}  // namespace
