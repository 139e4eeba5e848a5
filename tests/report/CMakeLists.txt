itasc_add_test(test_report SOURCES test_report.cpp LIBS itasc_report)
find_package(nlohmann_json 3.11 REQUIRED)
target_link_libraries(test_report PRIVATE nlohmann_json::nlohmann_json)

# The drawer run's report in a real headless Chromium (Debian `chromium`, driven by
# playwright-core from web/report/node_modules). Once, in the release flavour: the browser does
# not run the sanitized code.
if(NOT ITASC_SANITIZE)
  add_test(NAME Report.DrawerRunInHeadlessChromium
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:itasc>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(Report.DrawerRunInHeadlessChromium PROPERTIES TIMEOUT 300 LABELS browser RUN_SERIAL TRUE)
endif()
