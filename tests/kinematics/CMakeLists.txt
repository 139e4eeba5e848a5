itasc_add_test(test_kinematics
  SOURCES test_model.cpp test_vkc.cpp test_cli.cpp test_robust.cpp
  LIBS itasc_kinematics itasc_runtime PkgConfig::KDL KDL::kdl_parser PkgConfig::TINYXML2)
