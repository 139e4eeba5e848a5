itasc_add_test(test_fsm SOURCES test_engine.cpp test_checks.cpp LIBS itasc_fsm)
