# What a user of the package relies on: the examples do what their READMEs say, and the installed
# package builds and runs programs (tests/package/consume.sh does each step).
itasc_add_test(test_package SOURCES test_examples.cpp test_registry.cpp LIBS itasc_runtime)

set(consume "${CMAKE_CURRENT_SOURCE_DIR}/consume.sh")
set(work "${CMAKE_BINARY_DIR}/package-test")
set(prefix "${work}/prefix")
set(data "${prefix}/${ITASC_DATA_SUBDIR}")
set(drawer "${PROJECT_SOURCE_DIR}/examples/02_open_drawer/app.lua")

# Once for all the tests below: a fresh install of this build.
add_test(NAME Package.Install COMMAND ${consume} install ${CMAKE_BINARY_DIR} ${prefix})
set_tests_properties(Package.Install PROPERTIES FIXTURES_SETUP itasc_installed)

# The installed binary finds its data under the prefix, from anywhere, without the source tree.
add_test(NAME Package.InstalledBinaryFindsItsDataUnderThePrefix
  COMMAND ${prefix}/${CMAKE_INSTALL_BINDIR}/itasc version WORKING_DIRECTORY /)
set_tests_properties(Package.InstalledBinaryFindsItsDataUnderThePrefix PROPERTIES
  FIXTURES_REQUIRED itasc_installed ENVIRONMENT_MODIFICATION "ITASC_DATA_DIR=unset:"
  PASS_REGULAR_EXPRESSION "data: ${data}\n")
add_test(NAME Package.InstalledBinaryChecksTheDrawer
  COMMAND ${prefix}/${CMAKE_INSTALL_BINDIR}/itasc check ${drawer} WORKING_DIRECTORY /)
set_tests_properties(Package.InstalledBinaryChecksTheDrawer PROPERTIES
  FIXTURES_REQUIRED itasc_installed ENVIRONMENT_MODIFICATION "ITASC_DATA_DIR=unset:"
  PASS_REGULAR_EXPRESSION "app.lua: 0 errors, 0 warnings\n")

# itasc_consumer_test(<name> <folder> <cmake|pkgconfig> [PASS <regex>] [ARGS ...]): build the
# program of <folder> against the installed package and run it in <folder> with ARGS; it passes
# when it exits 0 (and its output matches PASS). A program linked against itasc finds the data
# through ITASC_DATA_DIR here: it is not installed under the prefix.
function(itasc_consumer_test name folder mode)
  cmake_parse_arguments(C "" "PASS" "ARGS" ${ARGN})
  add_test(NAME ${name} COMMAND ${consume} ${mode} ${prefix} ${folder} ${work}/${name} ${C_ARGS})
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED itasc_installed
    ENVIRONMENT "ITASC_DATA_DIR=${data}" TIMEOUT 300)
  if(C_PASS)
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${C_PASS}")
  endif()
endfunction()

# The sanitizer flavour's libraries need its runtime in every program: consumers are release-only.
if(ITASC_SANITIZE)
  return()
endif()

set(loaded "loaded drawer_opening: 1 robot\\(s\\), 4 task\\(s\\), solver iTaSC::WDLSPriorVelSolver\n")
itasc_consumer_test(Package.FindPackageConsumerLoadsTheDrawer
  ${CMAKE_CURRENT_SOURCE_DIR}/consumer cmake PASS "${loaded}" ARGS ${drawer})
itasc_consumer_test(Package.PkgConfigConsumerLoadsTheDrawer
  ${CMAKE_CURRENT_SOURCE_DIR}/consumer pkgconfig PASS "${loaded}" ARGS ${drawer})

# Every example with a CMakeLists.txt (examples/NN_name/) is a program built against the installed
# package with find_package(itasc) and run without arguments in its folder.
file(GLOB example_lists CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*/CMakeLists.txt")
foreach(list IN LISTS example_lists)
  get_filename_component(folder "${list}" DIRECTORY)
  get_filename_component(example "${folder}" NAME)
  itasc_consumer_test(Package.Example.${example} ${folder} cmake)
endforeach()

# The embedding example's joint trajectory equals the installed `itasc run`'s log to 1e-12.
add_test(NAME Package.EmbedTrajectoryEqualsItascRun
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/embed_equals_run.sh ${consume} ${prefix}
          ${prefix}/${CMAKE_INSTALL_BINDIR} ${PROJECT_SOURCE_DIR}/examples/04_embed
          ${work}/EmbedTrajectory ${drawer})
set_tests_properties(Package.EmbedTrajectoryEqualsItascRun PROPERTIES
  FIXTURES_REQUIRED itasc_installed ENVIRONMENT "ITASC_DATA_DIR=${data}" TIMEOUT 300)
