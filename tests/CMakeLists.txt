include(GoogleTest)
# Where the tests find examples/ (the bundled problem files).
set(PETUNE_SOURCE_DIR_DEFINE PETUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(petune_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main petune_warnings)
  target_compile_definitions(${name} PRIVATE ${PETUNE_SOURCE_DIR_DEFINE})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(generate)
if(PETUNE_BUILD_TUNING)
  add_subdirectory(objectives)
  add_subdirectory(tuning)
  add_subdirectory(cli)
  # Not in the sanitizer build (scripts/sanitize.sh builds three test
  # targets only and runs every test that is not *_NOT_BUILT).
  if(NOT PETUNE_SANITIZE AND NOT PETUNE_FUZZ)
    add_subdirectory(package)
  endif()
endif()
if(PETUNE_PYTHON)
  add_subdirectory(python)
endif()
