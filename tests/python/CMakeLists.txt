# The Python module: pytest on the build tree's package (test_*.py here,
# docs/library.md's Python quick start included), and the issue's check on
# the installed one (tests/package installs it).
add_test(NAME python_pytest
         COMMAND ${PETUNE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_pytest PROPERTIES
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;PETUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PETUNE_EXE=$<TARGET_FILE:petune>")

if(PETUNE_BUILD_TUNING)
  add_test(NAME python_installed
           COMMAND ${PETUNE_PYTHON_EXECUTABLE} -c
                   "import petune; print(petune.simulate(petune.examples.paper()).messages)")
  set_tests_properties(python_installed PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/package-prefix/${PETUNE_PYTHON_INSTALL_DIR}"
                       FIXTURES_REQUIRED petune_installed PASS_REGULAR_EXPRESSION "^173\n$")
endif()
