itasc_add_test(test_lsp SOURCES test_lsp.cpp LIBS itasc_lsp)
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(test_lsp PRIVATE nlohmann_json::nlohmann_json)
