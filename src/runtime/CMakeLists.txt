add_library(itasc_runtime
  components.cpp
  driver.cpp
  properties.cpp)
target_link_libraries(itasc_runtime PUBLIC itasc_core Eigen3::Eigen PRIVATE PkgConfig::TINYXML2)
# The engine joins every layer; it is built once they are all there.
if(TARGET itasc_model AND TARGET itasc_kinematics AND TARGET itasc_solver AND TARGET itasc_fsm)
  target_sources(itasc_runtime PRIVATE engine.cpp registry.cpp)
  target_link_libraries(itasc_runtime PUBLIC itasc_model itasc_kinematics itasc_solver itasc_fsm)
  set(ITASC_RUNTIME_ENGINE ON PARENT_SCOPE)
endif()
