# Every src/cli/*.cpp is compiled into the executable, so a command registers itself by existing.
# The objects are a library of their own so that a test build of the command line
# (tests/runtime: itasc_faulty, with fault-injecting component types) links the same objects.
file(GLOB ITASC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(itasc_cli_objects OBJECT ${ITASC_CLI_SOURCES})
foreach(layer IN LISTS ITASC_LAYERS)
  target_link_libraries(itasc_cli_objects PUBLIC itasc_${layer})
endforeach()
target_link_libraries(itasc_cli_objects PUBLIC itasc_ros)  # `itasc sim-node`, the RosDriver registry entry
# Drivers above the runtime register themselves as built-in types (runtime::RegisterBuiltin):
# linked whole, or the linker would drop the unreferenced registration.
target_link_libraries(itasc_cli_objects PUBLIC "$<LINK_LIBRARY:WHOLE_ARCHIVE,itasc_mujoco>")
add_executable(itasc)
target_link_libraries(itasc PRIVATE itasc_cli_objects)
set_target_properties(itasc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
