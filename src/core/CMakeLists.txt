add_library(itasc_core
  diagnostic.cpp
  files.cpp
  source.cpp
  suggest.cpp)
target_include_directories(itasc_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The last place data_dir() looks (a user's program, linked against an installed itasc). On
# source.cpp only, so that the other files' command lines stay the same everywhere (ccache).
set_source_files_properties(source.cpp PROPERTIES
  COMPILE_DEFINITIONS ITASC_INSTALL_DATA_DIR="${CMAKE_INSTALL_PREFIX}/${ITASC_DATA_SUBDIR}")
