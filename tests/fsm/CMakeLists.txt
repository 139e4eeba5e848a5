itasc_add_test(test_fsm SOURCES test_engine.cpp test_checks.cpp test_resolve.cpp test_limits.cpp LIBS itasc_fsm)
# test_resolve.cpp drives the Lua-free resolver through its internal header.
target_include_directories(test_fsm PRIVATE ${PROJECT_SOURCE_DIR}/src/fsm)
