# `cmake --install`: the libraries, the public headers, the shipped data (robots/, fsm/), the
# `itasc` binary, a CMake package (find_package(itasc) -> itasc::itasc) and a pkg-config file.
include(CMakePackageConfigHelpers)

set(ITASC_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/itasc")
set(ITASC_LIBRARIES)
foreach(layer IN LISTS ITASC_LAYERS)
  list(APPEND ITASC_LIBRARIES itasc_${layer})
endforeach()

# itasc::itasc: every layer (a program needs no link order). In this build tree too.
add_library(itasc_itasc INTERFACE)
set_target_properties(itasc_itasc PROPERTIES EXPORT_NAME itasc)
target_link_libraries(itasc_itasc INTERFACE ${ITASC_LIBRARIES})
target_compile_features(itasc_itasc INTERFACE cxx_std_20)
add_library(itasc::itasc ALIAS itasc_itasc)

# The drivers beside the built-in simulation, as components of the package:
# find_package(itasc COMPONENTS ros mujoco) gives itasc::ros and itasc::mujoco. Each is linked
# whole (the MuJoCo driver registers itself as a built-in type; an unreferenced registration
# would be dropped by the linker otherwise).
set_target_properties(itasc_ros PROPERTIES EXPORT_NAME ros_library)
set_target_properties(itasc_mujoco PROPERTIES EXPORT_NAME mujoco_library)
set_target_properties(itasc_mujoco_lib PROPERTIES EXPORT_NAME mujoco_engine)
foreach(driver IN ITEMS ros mujoco)
  add_library(itasc_${driver}_whole INTERFACE)
  set_target_properties(itasc_${driver}_whole PROPERTIES EXPORT_NAME ${driver})
  # The installed name is the imported one (an export does not rename inside $<LINK_LIBRARY>).
  target_link_libraries(itasc_${driver}_whole INTERFACE
    "$<BUILD_INTERFACE:$<LINK_LIBRARY:WHOLE_ARCHIVE,itasc_${driver}>>"
    "$<INSTALL_INTERFACE:$<LINK_LIBRARY:WHOLE_ARCHIVE,itasc::${driver}_library>>")
  add_library(itasc::${driver} ALIAS itasc_${driver}_whole)
endforeach()

install(TARGETS ${ITASC_LIBRARIES} itasc_itasc itasc_ros itasc_mujoco itasc_mujoco_lib
                itasc_ros_whole itasc_mujoco_whole EXPORT itascTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS itasc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/itasc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY robots fsm DESTINATION ${ITASC_DATA_SUBDIR})

install(EXPORT itascTargets NAMESPACE itasc:: DESTINATION ${ITASC_CMAKE_DIR})
configure_package_config_file(cmake/itascConfig.cmake.in
  "${CMAKE_BINARY_DIR}/cmake/itascConfig.cmake"
  INSTALL_DESTINATION ${ITASC_CMAKE_DIR}
  PATH_VARS ITASC_DATA_SUBDIR)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/cmake/itascConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/cmake/itascConfig.cmake"
              "${CMAKE_BINARY_DIR}/cmake/itascConfigVersion.cmake"
  DESTINATION ${ITASC_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own place, so the installed tree can move.
file(RELATIVE_PATH ITASC_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
set(ITASC_PC_LIBS "")
# Static libraries: the users before the used.
set(_reversed ${ITASC_LIBRARIES})
list(REVERSE _reversed)
foreach(lib IN LISTS _reversed)
  string(APPEND ITASC_PC_LIBS " -l${lib}")
endforeach()
configure_file(cmake/itasc.pc.in "${CMAKE_BINARY_DIR}/itasc.pc" @ONLY)
install(FILES "${CMAKE_BINARY_DIR}/itasc.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
