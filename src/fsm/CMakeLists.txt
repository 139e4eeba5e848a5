add_library(itasc_fsm
  bus.cpp
  chart.cpp
  check.cpp
  dot.cpp
  host.cpp)
target_link_libraries(itasc_fsm PUBLIC itasc_core itasc_dsl PkgConfig::LUA)
