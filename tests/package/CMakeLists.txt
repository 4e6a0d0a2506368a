# The installed package (issue 12): `cmake --install` into a fresh prefix in
# the build tree, then an external CMake project (consumer/) that finds it
# with find_package(petune) and runs its checks and docs/library.md's C++
# quick start; the Python module is imported from the prefix too.
set(PETUNE_TEST_PREFIX ${CMAKE_BINARY_DIR}/package-prefix)
add_test(NAME package_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${PETUNE_TEST_PREFIX}
                 -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP petune_installed)

# The consumer reuses the installed static libraries: it compiles two files.
add_test(NAME package_consumer
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${PETUNE_TEST_PREFIX}
                 -DPETUNE_LIBRARY_DOC=${PROJECT_SOURCE_DIR}/docs/library.md
                 --test-command package_test)
set_tests_properties(package_consumer PROPERTIES FIXTURES_REQUIRED petune_installed
                     PASS_REGULAR_EXPRESSION "all checks passed" FAIL_REGULAR_EXPRESSION "FAIL")
# The quick start prints the paper's numbers.
add_test(NAME package_quickstart COMMAND ${CMAKE_CURRENT_BINARY_DIR}/consumer/quickstart)
set_tests_properties(package_quickstart PROPERTIES DEPENDS package_consumer
                     FIXTURES_REQUIRED petune_installed
                     PASS_REGULAR_EXPRESSION "messages 173.*certified")
