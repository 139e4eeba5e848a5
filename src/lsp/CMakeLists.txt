# `itasc lsp`: the Language Server Protocol for model, .cpf and statechart files.
find_package(nlohmann_json 3.11 REQUIRED)
add_library(itasc_lsp server.cpp knowledge.cpp text.cpp)
target_link_libraries(itasc_lsp PUBLIC itasc_core PRIVATE itasc_runtime itasc_model itasc_kinematics itasc_fsm
                      nlohmann_json::nlohmann_json)
