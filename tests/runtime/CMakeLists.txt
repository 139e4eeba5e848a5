if(ITASC_RUNTIME_ENGINE)
  itasc_add_test(test_runtime
    SOURCES test_properties.cpp test_components.cpp test_engine.cpp test_open_drawer.cpp
    LIBS itasc_runtime)
else()
  itasc_add_test(test_runtime SOURCES test_properties.cpp test_components.cpp LIBS itasc_runtime)
endif()
