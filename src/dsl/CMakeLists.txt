add_library(itasc_dsl
  sandbox.cpp)
target_link_libraries(itasc_dsl PUBLIC itasc_core PkgConfig::LUA)
