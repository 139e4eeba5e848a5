find_package(GTest REQUIRED)
include(GoogleTest)

# itasc_add_test(<name> SOURCES a.cpp b.cpp LIBS itasc_x ...): one GoogleTest executable.
function(itasc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} itasc_testing GTest::gtest GTest::gmock GTest::gtest_main)
  # malloc/calloc/realloc go through tests/support/alloc_counter.cpp, so allocation tests see them.
  target_link_options(${name} PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  # Started from the build folder on purpose: a test finds the sources through the compile
  # definitions of itasc_testing (support/support.hpp), not through its working directory.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "ITASC_BINARY=$<TARGET_FILE:itasc>")
endfunction()

add_library(itasc_testing OBJECT support/alloc_counter.cpp support/support.cpp)
target_include_directories(itasc_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(itasc_testing PUBLIC itasc_core)
target_compile_definitions(itasc_testing PUBLIC
  ITASC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PRIVATE ITASC_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ITASC_TEST_BINARY="$<TARGET_FILE:itasc>")

# Every layer has its tests (the command line's are with the layer each command serves).
foreach(layer IN LISTS ITASC_LAYERS)
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    message(FATAL_ERROR "layer '${layer}' has no tests/${layer}/CMakeLists.txt")
  endif()
  add_subdirectory(${layer})
endforeach()
# Hostile input against the whole tool (issue 20).
add_subdirectory(security)
# Drivers beside the built-in simulation.
add_subdirectory(mujoco)
# The ROS driver (src/drivers/ros), against a real rosmaster.
add_subdirectory(ros)
# The package as a user gets it: examples, install, consumers.
add_subdirectory(package)
