# report.html end to end: the page's data against the run's own files
# (test_report.cpp) and the page in headless Chromium driven by Selenium
# (test_report_browser.py: skipped, saying so, where chromium,
# chromium-driver or python3-selenium is missing).
petune_add_test(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE petune::report nlohmann_json::nlohmann_json)
target_compile_definitions(test_report PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_report petune)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PROJECT_SOURCE_DIR}/tests/asan_slow.cmake)

# A browser and whole runs: not in the sanitizer build.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND AND NOT PETUNE_SANITIZE AND NOT PETUNE_FUZZ)
  add_test(NAME report_browser
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_report_browser.py
                   --petune $<TARGET_FILE:petune> --source ${PROJECT_SOURCE_DIR}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
  # 77: chromium, chromium-driver or selenium missing (the test says which).
  # Alone (RUN_SERIAL): Chromium beside them would slow the suites that time
  # how fast a signal stops a run (tests/python's Ctrl-C cases, 5 s).
  set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE
                       LABELS "asan_slow;browser" ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()
