itasc_add_test(test_solver SOURCES test_wdls.cpp test_hqp.cpp LIBS itasc_solver)
# Eigen allocates with malloc, which the AllocationCounter (operator new) does not see: the solver
# tests also count malloc/calloc/realloc calls made from the code linked into them.
target_link_options(test_solver PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
