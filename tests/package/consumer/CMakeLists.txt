# An external project that uses an installed petune (tests/package): what a
# user's CMakeLists.txt needs is the find_package and the link line.
cmake_minimum_required(VERSION 3.20)
project(petune_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(petune 0.1 REQUIRED)

add_executable(package_test package_test.cpp)
target_link_libraries(package_test PRIVATE petune::tuning)
target_compile_definitions(package_test PRIVATE
                           PETUNE_EXAMPLES_DIR="${petune_EXAMPLES_DIR}")

# docs/library.md's C++ quick start, compiled as written (the first ```cpp
# block of the file).
if(PETUNE_LIBRARY_DOC)
  file(READ ${PETUNE_LIBRARY_DOC} doc)
  string(REGEX MATCH "```cpp\n([^`]*)```" block "${doc}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "${PETUNE_LIBRARY_DOC}: no ```cpp block")
  endif()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/quickstart.cpp "${CMAKE_MATCH_1}")
  add_executable(quickstart ${CMAKE_CURRENT_BINARY_DIR}/quickstart.cpp)
  target_link_libraries(quickstart PRIVATE petune::petune)
endif()
