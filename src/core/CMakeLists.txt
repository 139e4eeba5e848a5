add_library(itasc_core
  diagnostic.cpp
  files.cpp
  source.cpp
  suggest.cpp)
target_include_directories(itasc_core PUBLIC ${ITASC_SOURCE_DIR}/include)
# Only data_dir() needs the tree's path. Kept off every other file's command line, so that the
# compiler cache shares objects between clones of the tree (a path in -D defeats it).
set_source_files_properties(source.cpp PROPERTIES COMPILE_DEFINITIONS ITASC_SOURCE_DIR="${ITASC_SOURCE_DIR}")
