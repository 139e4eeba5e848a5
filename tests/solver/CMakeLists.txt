itasc_add_test(test_solver SOURCES test_wdls.cpp test_hqp.cpp test_dense.cpp LIBS itasc_solver)
# test_dense.cpp tests the kernels through their internal headers.
target_include_directories(test_solver PRIVATE ${PROJECT_SOURCE_DIR}/src/solver)
