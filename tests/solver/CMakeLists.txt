itasc_add_test(test_solver SOURCES test_wdls.cpp test_hqp.cpp LIBS itasc_solver)
