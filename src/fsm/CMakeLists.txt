add_library(itasc_fsm
  bus.cpp
  chart.cpp
  check.cpp
  dot.cpp
  loader.cpp
  lua_calls.cpp
  model_check.cpp
  resolve.cpp
  rfsm_api.cpp)
# itasc_model only for the `itasc check` pass over a compiled Model (model_check.cpp).
target_link_libraries(itasc_fsm PUBLIC itasc_core itasc_dsl itasc_model PkgConfig::LUA)
