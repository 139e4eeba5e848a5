find_package(GTest REQUIRED)
include(GoogleTest)

# itasc_add_test(<name> SOURCES a.cpp b.cpp LIBS itasc_x ...): one GoogleTest executable.
function(itasc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} itasc_testing GTest::gtest GTest::gmock GTest::gtest_main)
  # malloc/calloc/realloc go through tests/support/alloc_counter.cpp, so allocation tests see them.
  target_link_options(${name} PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${ITASC_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "ITASC_BINARY=$<TARGET_FILE:itasc>")
endfunction()

add_library(itasc_testing OBJECT support/alloc_counter.cpp)
target_include_directories(itasc_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

foreach(layer IN LISTS ITASC_LAYERS ITEMS cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()
if(TARGET itasc_ros)
  add_subdirectory(ros)
endif()
