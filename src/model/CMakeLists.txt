add_library(itasc_model catalog.cpp metamodel.cpp check.cpp)
target_link_libraries(itasc_model PUBLIC itasc_meta itasc_dsl itasc_core)
