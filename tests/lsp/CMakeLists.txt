find_package(nlohmann_json 3.11 REQUIRED)
# A scripted client drives the real `itasc lsp` over pipes.
itasc_add_test(test_lsp SOURCES test_lsp.cpp lsp_client.cpp LIBS itasc_core)
target_link_libraries(test_lsp PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_lsp itasc)
