itasc_add_test(test_codegen
  SOURCES test_cli.cpp test_dot.cpp test_orocos.cpp
  LIBS itasc_codegen PkgConfig::TINYXML2)

# The cpp target's program, built against the package installed by tests/package's fixture (a
# fresh prefix, nothing of the source tree) and compared with `itasc run`. Release only, as the
# package's consumers: the sanitizer flavour's libraries need its runtime in every program.
if(NOT ITASC_SANITIZE)
  add_executable(test_codegen_cpp test_cpp.cpp)
  target_link_libraries(test_codegen_cpp PRIVATE itasc_codegen itasc_testing GTest::gtest GTest::gtest_main)
  target_link_options(test_codegen_cpp PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  add_test(NAME Codegen.CppTargetAgainstTheInstalledPackage COMMAND test_codegen_cpp)
  set_tests_properties(Codegen.CppTargetAgainstTheInstalledPackage PROPERTIES
    FIXTURES_REQUIRED itasc_installed TIMEOUT 600
    ENVIRONMENT "ITASC_TEST_PREFIX=${CMAKE_BINARY_DIR}/package-test/prefix;ITASC_BINARY=$<TARGET_FILE:itasc>")

  # --target ros: the generated package's launch file run by roslaunch against a rosmaster of
  # the test's own (tests/ros/ros_harness), the node built against the installed package.
  add_executable(test_codegen_ros test_ros_package.cpp ${PROJECT_SOURCE_DIR}/tests/ros/ros_harness.cpp)
  target_include_directories(test_codegen_ros PRIVATE ${PROJECT_SOURCE_DIR}/tests/ros)
  target_link_libraries(test_codegen_ros PRIVATE itasc_codegen itasc_ros itasc_testing GTest::gtest GTest::gtest_main)
  target_link_options(test_codegen_ros PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
  add_test(NAME Codegen.RosTargetRoslaunchAgainstTheInstalledPackage COMMAND test_codegen_ros)
  set_tests_properties(Codegen.RosTargetRoslaunchAgainstTheInstalledPackage PROPERTIES
    FIXTURES_REQUIRED itasc_installed TIMEOUT 600
    ENVIRONMENT "ITASC_TEST_PREFIX=${CMAKE_BINARY_DIR}/package-test/prefix;ITASC_BINARY=$<TARGET_FILE:itasc>")
endif()
