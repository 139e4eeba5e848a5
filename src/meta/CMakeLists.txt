add_library(itasc_meta spec.cpp)
target_link_libraries(itasc_meta PUBLIC itasc_dsl itasc_core)
