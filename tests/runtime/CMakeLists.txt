itasc_add_test(test_runtime
  SOURCES test_properties.cpp test_components.cpp test_engine.cpp test_open_drawer.cpp
          test_run_regression.cpp
  LIBS itasc_runtime)
