if(ITASC_RUNTIME_ENGINE)
  itasc_add_test(test_runtime
    SOURCES test_properties.cpp test_components.cpp test_engine.cpp test_open_drawer.cpp
            test_run_regression.cpp
    LIBS itasc_runtime)
else()
  itasc_add_test(test_runtime SOURCES test_properties.cpp test_components.cpp LIBS itasc_runtime)
endif()
# Test data and examples are found from the source folder, whatever the working directory.
target_compile_definitions(test_runtime PRIVATE ITASC_TEST_SOURCE_DIR="${ITASC_SOURCE_DIR}")
