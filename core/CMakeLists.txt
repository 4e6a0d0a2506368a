# petune::core — model, validation, simulator. Eigen only.
add_library(petune_core
  src/model.cpp
  src/validate.cpp
  src/simulator.cpp
  src/follower_kernel.cpp
  src/follower_kernel_nv1.cpp
  src/follower_kernel_nv2.cpp
  src/follower_kernel_nv3.cpp
  src/paper_example.cpp
)
add_library(petune::core ALIAS petune_core)
target_include_directories(petune_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(petune_core PUBLIC Eigen3::Eigen PRIVATE petune_warnings)
