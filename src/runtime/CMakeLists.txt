add_library(itasc_runtime
  components.cpp
  driver.cpp
  properties.cpp)
target_link_libraries(itasc_runtime PUBLIC itasc_core Eigen3::Eigen PRIVATE PkgConfig::TINYXML2)
