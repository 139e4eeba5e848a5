# The browser report. The viewer (web/report: three.js, urdf-loader, uPlot, pinned in its
# package-lock.json) is fetched by scripts/deps.sh (`npm ci`) and bundled here by esbuild, with
# no network, into one script that is assembled into the library.
set(ITASC_WEB_REPORT ${PROJECT_SOURCE_DIR}/web/report)
set(ITASC_ESBUILD ${ITASC_WEB_REPORT}/node_modules/.bin/esbuild)
find_program(ITASC_NODE node)
if(NOT ITASC_NODE OR NOT EXISTS ${ITASC_ESBUILD})
  message(FATAL_ERROR "the report viewer's packages are missing (node and ${ITASC_ESBUILD}): "
                      "run scripts/deps.sh, which installs Node.js and runs `npm ci` in web/report")
endif()
file(GLOB ITASC_WEB_SOURCES CONFIGURE_DEPENDS ${ITASC_WEB_REPORT}/src/*)
set(ITASC_REPORT_BUNDLE ${CMAKE_CURRENT_BINARY_DIR}/report.js)
add_custom_command(
  OUTPUT ${ITASC_REPORT_BUNDLE}
  COMMAND ${ITASC_ESBUILD} src/index.js --bundle --minify --format=iife
          --loader:.css=text --legal-comments=eof --log-level=warning
          --outfile=${ITASC_REPORT_BUNDLE}
  DEPENDS ${ITASC_WEB_SOURCES} ${ITASC_WEB_REPORT}/package-lock.json
  WORKING_DIRECTORY ${ITASC_WEB_REPORT}
  COMMENT "Bundling the report viewer")
add_custom_target(itasc_report_bundle DEPENDS ${ITASC_REPORT_BUNDLE})

find_package(nlohmann_json 3.11 REQUIRED)
add_library(itasc_report report.cpp header.cpp bundle.cpp)
add_dependencies(itasc_report itasc_report_bundle)
set_source_files_properties(bundle.cpp PROPERTIES OBJECT_DEPENDS ${ITASC_REPORT_BUNDLE})
target_compile_definitions(itasc_report PRIVATE ITASC_REPORT_BUNDLE="${ITASC_REPORT_BUNDLE}")
target_link_libraries(itasc_report PUBLIC itasc_core itasc_runtime PRIVATE nlohmann_json::nlohmann_json)
