# libFuzzer targets (a separate configuration: scripts/build.sh fuzz, clang, ITASC_FUZZ=ON).
# The libraries are compiled with -fsanitize=fuzzer-no-link plus ASan/UBSan (top CMakeLists.txt);
# only the targets link libFuzzer's main.
set(ITASC_FUZZ_TARGETS model cpf urdf statechart)
foreach(t IN LISTS ITASC_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# (itasc::load, include/itasc/load.hpp, is the list of checks: no src/cli header needed.)
target_link_libraries(fuzz_model PRIVATE itasc_runtime itasc_model itasc_kinematics itasc_fsm)
target_link_libraries(fuzz_cpf PRIVATE itasc_runtime)
target_link_libraries(fuzz_urdf PRIVATE itasc_kinematics)
target_link_libraries(fuzz_statechart PRIVATE itasc_fsm)
add_custom_target(fuzz DEPENDS fuzz_model fuzz_cpf fuzz_urdf fuzz_statechart)

# The smoke run of the test suite: the committed regression inputs, then a few seconds of
# fuzzing from the seed corpus (scripts/fuzz.sh --smoke).
foreach(t IN LISTS ITASC_FUZZ_TARGETS)
  add_test(NAME fuzz_smoke_${t}
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --smoke ${t} 4
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz_smoke_${t} PROPERTIES
                       ENVIRONMENT "ITASC_FUZZ_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 300)
endforeach()
