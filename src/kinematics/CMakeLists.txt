add_library(itasc_kinematics
  catalog.cpp
  model.cpp
  urdf_loader.cpp
  vkc.cpp)
target_link_libraries(itasc_kinematics PUBLIC itasc_core Eigen3::Eigen
  PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML2)
