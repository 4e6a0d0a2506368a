cmake_minimum_required(VERSION 3.20)
project(petune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PETUNE_WERROR "Treat warnings in petune's own code as errors" ON)
option(PETUNE_BUILD_BENCHMARKS "Build the Google Benchmark executable petune_bench" ON)
option(PETUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# OFF builds only the Eigen::Dynamic follower kernel (the simulator's results
# are the same, only slower): a quick build for sanitizer jobs.
option(PETUNE_FIXED_KERNELS "Build the fixed-size follower kernels (the fast path)" ON)
# libFuzzer targets in fuzz/ (clang only; see scripts/sanitize.sh).
option(PETUNE_FUZZ "Build the libFuzzer targets (clang)" OFF)
include(CTest)  # provides BUILD_TESTING

# Warnings for our own targets only (dependencies are included as SYSTEM).
add_library(petune_warnings INTERFACE)
target_compile_options(petune_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor)
if(PETUNE_WERROR)
  target_compile_options(petune_warnings INTERFACE -Werror)
endif()
if(PETUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 under the sanitizers gives a false -Wmaybe-uninitialized inside
  # std::regex (libstdc++'s headers, inlined into our code).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(petune_warnings INTERFACE -Wno-error=maybe-uninitialized)
  endif()
endif()
if(PETUNE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PETUNE_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# All dependencies come from Debian packages.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(LAPACK REQUIRED)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_subdirectory(core)
add_subdirectory(core/io)
add_subdirectory(core/theory)
add_subdirectory(objectives)
add_subdirectory(tuning)
add_subdirectory(cli)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PETUNE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(PETUNE_FUZZ)
  add_subdirectory(fuzz)
endif()
