add_library(itasc_runtime
  chart_api.cpp
  components.cpp
  compliance.cpp
  cycle.cpp
  deploy.cpp
  driver.cpp
  engine.cpp
  fault.cpp
  inline_properties.cpp
  load.cpp
  properties.cpp
  registry.cpp
  saturation.cpp
  stall.cpp
  # Issue 14 (tracing): the partial controller, the Lissajous and Cartesian generators, frames.
  partial_pff.cpp
  lissajous.cpp
  cartesian_generator.cpp
  model_frames.cpp)
# The engine joins every layer below it.
target_link_libraries(itasc_runtime
  PUBLIC itasc_core itasc_model itasc_kinematics itasc_solver itasc_fsm Eigen3::Eigen
  PRIVATE PkgConfig::TINYXML2)
