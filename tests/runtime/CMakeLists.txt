itasc_add_test(test_runtime
  SOURCES test_properties.cpp test_components.cpp
  LIBS itasc_runtime)
