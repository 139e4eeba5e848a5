# Every src/cli/*.cpp is compiled into the executable, so a command registers itself by existing.
file(GLOB ITASC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(itasc ${ITASC_CLI_SOURCES})
foreach(layer IN LISTS ITASC_LAYERS)
  target_link_libraries(itasc PRIVATE itasc_${layer})
endforeach()
target_link_libraries(itasc PRIVATE itasc_ros)  # `itasc sim-node`, the RosDriver registry entry
# Drivers above the runtime register themselves as built-in types (runtime::RegisterBuiltin):
# linked whole, or the linker would drop the unreferenced registration.
target_link_libraries(itasc PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,itasc_mujoco>")
set_target_properties(itasc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
