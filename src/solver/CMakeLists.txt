add_library(itasc_solver
  problem.cpp
  common.cpp
  wdls.cpp
  hqp.cpp
  hqp_active_set.cpp)
target_link_libraries(itasc_solver PUBLIC itasc_core Eigen3::Eigen)
target_compile_options(itasc_solver PRIVATE -fno-math-errno)  # sqrt inline, no errno branch
