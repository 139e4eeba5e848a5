# itasc::MujocoDriver: the scene in MuJoCo 2.2 physics (Debian 12: libmujoco-dev).
# Debian's mujocoConfig.cmake names /usr/include/libqhull_r/ as an include directory, which only
# libqhull-dev provides and MuJoCo's public headers never include: find the library directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(itasc_mujoco_lib INTERFACE)
target_include_directories(itasc_mujoco_lib SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(itasc_mujoco_lib INTERFACE ${MUJOCO_LIBRARY})
add_library(MuJoCo::mujoco ALIAS itasc_mujoco_lib)

add_library(itasc_mujoco
  mujoco_driver.cpp
  register.cpp
  scene_mjcf.cpp)
target_link_libraries(itasc_mujoco
  PUBLIC itasc_core itasc_runtime
  PRIVATE itasc_kinematics MuJoCo::mujoco PkgConfig::URDFDOM)
