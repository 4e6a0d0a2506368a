# Included by scripts/sanitize.sh through CMAKE_PROJECT_INCLUDE: a unity
# build (one translation unit per batch of files: Eigen's decompositions
# compiled once, about a third less build time) for the Eigen-heavy
# libraries whose files have distinct file-local names; every other target
# file by file (tuning/src has same-named file-local helpers, e.g. Fmt in
# tuner.cpp and pareto.cpp). Deferred: the targets exist only at the end.
function(petune_sanitize_unity)
  foreach(target IN ITEMS petune_core petune_io petune_theory petune_objectives)
    if(TARGET ${target})
      set_target_properties(${target} PROPERTIES UNITY_BUILD ON)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL petune_sanitize_unity)
