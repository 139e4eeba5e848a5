itasc_add_test(test_sandbox SOURCES test_sandbox.cpp LIBS itasc_dsl)
