include(GoogleTest)
# Where the tests find examples/ (the bundled problem files).
set(PETUNE_SOURCE_DIR_DEFINE PETUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One precompiled header for every test target (PETUNE_PCH, on with clang:
# cmake/build_speed.cmake): GoogleTest, nlohmann/json and Eigen/Core, built
# with test_tuning (test_simulator without the tuning library) and reused by
# the others, files of one target too (e.g. test_cli_edges.cpp 52 s -> 41 s
# CPU in the sanitizer build). Valid because the test targets share their
# flags and the owner's definitions (PETUNE_SOURCE_DIR, GTEST_HAS_PTHREAD)
# are everyone's; clang accepts the users' own (PETUNE_EXE), which those
# headers do not use. CMake makes the users wait for the whole owner.
if(PETUNE_BUILD_TUNING)
  set(PETUNE_TEST_PCH_OWNER test_tuning)
else()
  set(PETUNE_TEST_PCH_OWNER test_simulator)
endif()

function(petune_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main petune_warnings)
  target_compile_definitions(${name} PRIVATE ${PETUNE_SOURCE_DIR_DEFINE})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # shared test headers
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  if(PETUNE_PCH)
    if(name STREQUAL PETUNE_TEST_PCH_OWNER)
      target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Core>)
    else()
      set_property(GLOBAL APPEND PROPERTY PETUNE_TEST_PCH_USERS ${name})
    endif()
  endif()
endfunction()
# Deferred: the owner is defined after the core, io and theory tests.
function(petune_test_pch_reuse)
  get_property(users GLOBAL PROPERTY PETUNE_TEST_PCH_USERS)
  foreach(name IN LISTS users)
    set_property(TARGET ${name} PROPERTY PRECOMPILE_HEADERS_REUSE_FROM ${PETUNE_TEST_PCH_OWNER})
  endforeach()
endfunction()
if(PETUNE_PCH)
  cmake_language(DEFER CALL petune_test_pch_reuse)
endif()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(generate)
add_subdirectory(objectives)
add_subdirectory(codegen)
add_subdirectory(cli)
if(PETUNE_BUILD_TUNING)
  add_subdirectory(search)
  add_subdirectory(tuning)
  add_subdirectory(report)
  if(PETUNE_WITH_MPI)
    add_subdirectory(mpi)
    add_subdirectory(slurm)
  endif()
  # Not in the sanitizer build (scripts/sanitize.sh builds three test
  # targets only and runs every test that is not *_NOT_BUILT).
  if(NOT PETUNE_SANITIZE AND NOT PETUNE_FUZZ)
    add_subdirectory(package)
  endif()
endif()
if(PETUNE_PYTHON)
  add_subdirectory(python)
endif()

# The layering of docs/design.md §4.1: no upward include, CLI11 in cli only.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME layering COMMAND ${Python3_EXECUTABLE}
           ${PROJECT_SOURCE_DIR}/scripts/check-layering.py ${PROJECT_SOURCE_DIR})
endif()
