# Build time only (the code compiled is the same): unity builds and
# precompiled headers. Included by the top-level CMakeLists.txt.
#
# PETUNE_UNITY: unity builds (one translation unit per batch of up to 8
# files: the headers parsed and the shared templates instantiated and
# optimised once per batch instead of once per file) for the libraries core,
# io, theory, objectives and tuning, the petune executable (cli/) and the
# test targets of several files (test_simulator, test_io, test_objectives,
# test_tuning). Their files have distinct file-local names (a unity batch
# fails to compile otherwise: shared helpers live in private headers such as
# tuning/src/format.hpp). The fixed-size follower kernels and Eigen's
# decompositions (core/src/eigen_solvers_*.cpp) stay one file each (long
# files: separate ones build in parallel).
option(PETUNE_UNITY "Unity builds (build time only)" ON)
# PETUNE_PCH: precompiled headers (nlohmann/json, Eigen/Core, CLI11,
# GoogleTest): tuning and the petune executable each their own, the test
# targets one for all (tests/CMakeLists.txt). On by default with clang only
# (the sanitizer builds): there a file of tuning/src takes about 30 % less
# CPU time (e.g. journal.cpp 14.9 s -> 10.0 s). GCC 12 gains 1-2 s a file at
# -O3 at most, and with the headers precompiled it reports its false
# -Warray-bounds inside std::string (char_traits.h) in test files, which
# -Werror makes fatal.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(_petune_pch_default ON)
else()
  set(_petune_pch_default OFF)
endif()
option(PETUNE_PCH "Precompiled headers for the targets of several files (build time only)"
       ${_petune_pch_default})

function(petune_unity target)
  if(PETUNE_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON)
  endif()
endfunction()

# petune_pch(TARGET HEADER...): HEADER as "<nlohmann/json.hpp>".
function(petune_pch target)
  if(PETUNE_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
