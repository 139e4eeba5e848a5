itasc_add_test(test_mujoco
  SOURCES test_mujoco_driver.cpp test_drawer_physics.cpp
  LIBS itasc_mujoco itasc_kinematics MuJoCo::mujoco PkgConfig::URDFDOM PkgConfig::KDL KDL::kdl_parser)
