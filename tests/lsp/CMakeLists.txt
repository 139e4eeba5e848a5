find_package(nlohmann_json 3.11 REQUIRED)
# A scripted client drives the real `itasc lsp` over pipes.
itasc_add_test(test_lsp SOURCES test_lsp.cpp lsp_client.cpp LIBS itasc_core)
target_link_libraries(test_lsp PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_lsp itasc)

# The editor set-ups of editors/: Neovim's snippet in Lua with a stand-in `vim`, VS Code's
# extension in Node.js with stand-ins for the modules VS Code provides, starting the real server.
itasc_add_test(test_editors SOURCES test_editors.cpp LIBS PkgConfig::LUA)
find_program(ITASC_NODE node REQUIRED)  # scripts/deps.sh installs Node.js
add_test(NAME Lsp.VsCodeExtensionStartsItascLsp
         COMMAND ${ITASC_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/vscode_extension_test.cjs
                 ${PROJECT_SOURCE_DIR}/editors/vscode $<TARGET_FILE:itasc>)
set_tests_properties(Lsp.VsCodeExtensionStartsItascLsp PROPERTIES TIMEOUT 60)
