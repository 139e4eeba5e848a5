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

install(TARGETS ${ITASC_LIBRARIES} itasc_itasc EXPORT itascTargets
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
