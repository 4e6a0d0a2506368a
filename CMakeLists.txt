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
# The search wing (docs/library.md): OFF builds everything but petune::search,
# petune::tuning and petune::mpi (no NLopt, SQLite, pagmo2): the petune
# executable then answers tune and pareto with the unavailable InputError.
option(PETUNE_BUILD_TUNING "Build petune::search and petune::tuning (tune, pareto)" ON)
# Optional backends: a method, metric or command whose backend is off fails
# with the InputError of core/internal/unavailable.hpp naming it and the option.
option(PETUNE_WITH_CERES "Ceres: the ceres method, the decay_rate/ultimate_bound fit" ON)
option(PETUNE_WITH_IPOPT "Ipopt: petune design" ON)
option(PETUNE_WITH_PAGMO "pagmo2: cmaes, xnes, sade, pso; nsga2, moead, nspso" ON)
set(_petune_python_default ON)
if(PETUNE_SANITIZE OR PETUNE_FUZZ OR NOT PETUNE_BUILD_TUNING)
  set(_petune_python_default OFF)
endif()
option(PETUNE_PYTHON "Build the Python module petune (pybind11)" ${_petune_python_default})
# MPI evaluation for tune and pareto (mpi/, docs/cluster.md): on by default
# when an MPI (Debian: libopenmpi-dev) is found, except in the sanitizer and
# fuzz builds (Open MPI's own allocations would be LeakSanitizer findings).
# OFF builds exactly what was built before it existed.
set(_petune_mpi_default OFF)
if(PETUNE_BUILD_TUNING AND NOT PETUNE_SANITIZE AND NOT PETUNE_FUZZ)
  find_package(MPI QUIET COMPONENTS C)
  if(MPI_C_FOUND)
    set(_petune_mpi_default ON)
  endif()
endif()
option(PETUNE_WITH_MPI "MPI evaluation for petune tune and pareto (mpirun; docs/cluster.md)"
       ${_petune_mpi_default})
include(CTest)  # provides BUILD_TESTING
include(cmake/build_speed.cmake)
include(cmake/rooms.cmake)
include(GNUInstallDirs)
# The static libraries are linked into the Python module (a shared object).
if(PETUNE_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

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
find_package(LAPACK REQUIRED)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)
# Header-only Lanczos / Arnoldi (libspectra-dev), used privately by petune::theory.
find_package(spectra 1.0 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
if(PETUNE_WITH_CERES)
  find_package(Ceres REQUIRED)
endif()
if(PETUNE_WITH_IPOPT)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
endif()
if(PETUNE_BUILD_TUNING)
  find_package(NLopt REQUIRED)
  find_package(SQLite3 REQUIRED)
  if(PETUNE_WITH_PAGMO)
    find_package(Pagmo REQUIRED)
  endif()
  if(PETUNE_WITH_MPI)
    find_package(MPI REQUIRED COMPONENTS C)
  endif()
endif()

# One folder, one target; dependencies flow downwards only (docs/design.md §4):
#   cli -> tuning -> search -> objectives -> io, theory -> core
#   cli -> design, codegen, generate -> core (+ theory, io)
#   cli -> report -> io -> core
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(theory)
add_subdirectory(generate)
add_subdirectory(objectives)
add_subdirectory(codegen)
add_subdirectory(design)
add_subdirectory(report)
if(PETUNE_BUILD_TUNING)
  add_subdirectory(search)
  add_subdirectory(tuning)
  add_subdirectory(api)
  if(PETUNE_WITH_MPI)
    add_subdirectory(mpi)
  endif()
endif()
add_subdirectory(cli)
if(PETUNE_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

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
