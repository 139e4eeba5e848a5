add_library(itasc_core
  diagnostic.cpp
  files.cpp
  source.cpp
  suggest.cpp)
target_include_directories(itasc_core PUBLIC ${ITASC_SOURCE_DIR}/include)
target_compile_definitions(itasc_core PUBLIC ITASC_SOURCE_DIR="${ITASC_SOURCE_DIR}")
