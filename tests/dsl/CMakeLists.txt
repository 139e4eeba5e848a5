itasc_add_test(test_sandbox SOURCES test_sandbox.cpp LIBS itasc_dsl)
itasc_add_test(test_loader SOURCES test_loader.cpp LIBS itasc_dsl)
