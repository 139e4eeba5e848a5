add_library(itasc_meta spec.cpp)
target_include_directories(itasc_meta PUBLIC ${ITASC_SOURCE_DIR}/include)
target_link_libraries(itasc_meta PUBLIC itasc_dsl itasc_core)
