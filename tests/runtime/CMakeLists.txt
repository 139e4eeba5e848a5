itasc_add_test(test_runtime
  SOURCES test_properties.cpp test_components.cpp test_engine.cpp test_open_drawer.cpp
          test_run_regression.cpp
  LIBS itasc_runtime)

# Smoothness, acceleration limits and faults of whole runs, judged from their logs (issue 21);
# poses checked against Orocos KDL.
itasc_add_test(test_motion
  SOURCES test_motion.cpp
  LIBS itasc_runtime PkgConfig::KDL KDL::kdl_parser)
