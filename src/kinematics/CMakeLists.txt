add_library(itasc_kinematics
  fixed_frame.cpp
  urdf_files.cpp
  verify.cpp
  model.cpp
  urdf_loader.cpp
  vkc.cpp)
target_link_libraries(itasc_kinematics PUBLIC itasc_core Eigen3::Eigen
  PRIVATE itasc_model PkgConfig::URDFDOM PkgConfig::TINYXML2)
