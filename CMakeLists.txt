cmake_minimum_required(VERSION 3.25)
project(itasc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(ITASC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ITASC_BUILD_TESTS "Build the test suites" ON)
option(ITASC_BUILD_BENCHMARKS "Build the benchmark program" ON)
option(ITASC_FUZZ "Build the libFuzzer targets of fuzz/ (clang) instead of the program and tests" OFF)

# No -march=native: KDL's Eigen-based types crossing the library boundary need the default ABI.
add_compile_options(-Wall -Wextra -Wpedantic -Werror)
# GCC 12 reports false -Wrestrict and -Wmaybe-uninitialized inside std::string and Eigen at -O2 and
# above (GCC bugs 105329, 105562); they would turn the build red on library code, not ours.
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-restrict> $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(ITASC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(ITASC_SANITIZE=1)
endif()
if(ITASC_FUZZ)
  # Coverage for libFuzzer and the sanitizers on every library; float-cast-overflow catches a
  # double too large for the int it is cast to. Clang's warnings differ from GCC's, which -Werror
  # is tuned for: they stay warnings here.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -Wno-error)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  add_compile_definitions(ITASC_SANITIZE=1 ITASC_FUZZ=1)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(KDL REQUIRED IMPORTED_TARGET orocos-kdl)
# kdl_parser's .pc file drags in ROS packages (pluginlib, rosconsole) it needs no headers of.
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
add_library(itasc_kdl_parser INTERFACE)
target_link_libraries(itasc_kdl_parser INTERFACE ${KDL_PARSER_LIBRARY} PkgConfig::KDL PkgConfig::URDFDOM)
add_library(KDL::kdl_parser ALIAS itasc_kdl_parser)

include(GNUInstallDirs)
# The shipped data (robots/, fsm/) lives in <prefix>/share/itasc; itasc::data_dir() finds it next
# to the running executable. The build tree gets the same layout, as links to the sources, so the
# binaries and tests built here use the sources' robots and statecharts as they are edited.
set(ITASC_DATA_SUBDIR "${CMAKE_INSTALL_DATADIR}/itasc")
set(ITASC_BUILD_DATA_DIR "${CMAKE_BINARY_DIR}/${ITASC_DATA_SUBDIR}")
file(MAKE_DIRECTORY "${ITASC_BUILD_DATA_DIR}")
foreach(data robots fsm)
  file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/${data}" "${ITASC_BUILD_DATA_DIR}/${data}" SYMBOLIC)
endforeach()

# One library target per layer, in the order data flows; a layer's folder owns its CMakeLists.txt.
# Every layer is built: a missing folder is an error, never a smaller build.
set(ITASC_LAYERS core dsl meta model kinematics solver fsm runtime codegen report lsp)
foreach(layer IN LISTS ITASC_LAYERS)
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/CMakeLists.txt")
    message(FATAL_ERROR "layer '${layer}' is in ITASC_LAYERS but src/${layer}/CMakeLists.txt is missing")
  endif()
  add_subdirectory(src/${layer})
endforeach()
if(ITASC_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()
# Drivers beside the built-in simulation; each needs the engine's contract (runtime/io.hpp).
add_subdirectory(src/drivers/mujoco)
# ROS 1 (itasc_ros).
add_subdirectory(src/drivers/ros)
add_subdirectory(src/cli)
include(cmake/install.cmake)

if(ITASC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ITASC_BUILD_BENCHMARKS AND NOT ITASC_SANITIZE)
  add_subdirectory(bench)
endif()
