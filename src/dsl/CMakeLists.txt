add_library(itasc_dsl
  sandbox.cpp
  sandbox_lib.cpp
  value.cpp
  source_map.cpp
  loader.cpp)
target_link_libraries(itasc_dsl PUBLIC itasc_core PkgConfig::LUA)
