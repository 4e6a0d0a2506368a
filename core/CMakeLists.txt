# petune::core — model, validation, simulator. Eigen only. src/simulator: the
# simulator's model and loop; src/trigger: the channels' decisions (PETM-A/B/C)
# and the network model; src/kernels: the right-hand sides (follower and lane
# kernels).
add_library(petune_core
  src/model.cpp
  src/validate.cpp
  src/channels.cpp
  src/metric_table.cpp
  src/work_limits.cpp
  src/paper_example.cpp
  src/kernels/follower_kernel.cpp
  src/simulator/simulator.cpp
  # In this order a unity build has the run's loop, its metrics and the
  # channel checks in one batch (up to 8 files a batch).
  src/simulator/simulate.cpp
  src/simulator/run_metrics.cpp
  src/trigger/petm_a.cpp
  src/trigger/petm_b.cpp
  src/trigger/petm_c.cpp
  src/trigger/sensor_instant.cpp
  src/trigger/random_draws.cpp
  src/thread_pool.cpp
  src/eigen_solvers_real.cpp
  src/eigen_solvers_complex.cpp
)
# The fixed-size kernels are most of core's build time (PETUNE_FIXED_KERNELS).
if(PETUNE_FIXED_KERNELS)
  target_sources(petune_core PRIVATE
    src/kernels/follower_kernel_nv1.cpp
    src/kernels/follower_kernel_nv2.cpp
    src/kernels/follower_kernel_nv3.cpp
  )
  set_source_files_properties(src/kernels/follower_kernel_nv1.cpp
                              src/kernels/follower_kernel_nv2.cpp
                              src/kernels/follower_kernel_nv3.cpp
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# Lane kernels (core/src/kernels/lane_kernel.hpp): generic code in every build (the
# sanitizer builds test it too), AVX2 and AVX-512VL code chosen at run time
# on x86-64 with the fixed-size kernels. -ffp-contract=off keeps a * b + c
# two roundings on every target, so all of them compute the same numbers;
# -fno-math-errno lets square roots be vector instructions (the kernels
# never read errno).
target_sources(petune_core PRIVATE src/kernels/lane_kernel_generic.cpp)
set(_petune_lane_files src/kernels/lane_kernel_generic.cpp)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mavx512f -mavx512vl" PETUNE_COMPILER_HAS_AVX512VL)
if(PETUNE_FIXED_KERNELS AND PETUNE_COMPILER_HAS_AVX512VL
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(petune_core PRIVATE src/kernels/lane_kernel_avx2.cpp
                                     src/kernels/lane_kernel_avx512.cpp)
  list(APPEND _petune_lane_files src/kernels/lane_kernel_avx2.cpp
                                 src/kernels/lane_kernel_avx512.cpp)
  set_source_files_properties(src/kernels/lane_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(src/kernels/lane_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx2;-mavx512f;-mavx512vl")
  set_source_files_properties(src/kernels/lane_kernel_generic.cpp PROPERTIES COMPILE_DEFINITIONS
                              PETUNE_LANE_X86=1)
endif()
set_source_files_properties(${_petune_lane_files} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
foreach(_file ${_petune_lane_files})
  set_property(SOURCE ${_file} APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off -fno-math-errno)
endforeach()
# Eigen's decompositions, declared extern in petune/core/internal/eigen_solvers.hpp:
# two long files of their own (builds in parallel with the unity batch).
set_source_files_properties(src/eigen_solvers_real.cpp src/eigen_solvers_complex.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
petune_unity(petune_core)
target_compile_definitions(petune_core PRIVATE PETUNE_FIXED_KERNELS=$<BOOL:${PETUNE_FIXED_KERNELS}>)
# core/src's private headers by folder: "kernels/lane_kernel.hpp" and so on.
target_include_directories(petune_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
petune_room(core)
target_link_libraries(petune_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:petune_warnings>)
