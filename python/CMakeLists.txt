# The Python module petune (docs/library.md): the extension petune._petune
# (pybind11) and the package python/petune/. The build tree's
# ${CMAKE_BINARY_DIR}/python is importable (PYTHONPATH); `cmake --install`
# puts the package into PETUNE_PYTHON_INSTALL_DIR under the prefix.
#
# Debian's interpreter first: numpy, scipy and pytest come from its packages
# (python3-numpy, ...), which another python3 on PATH (pyenv, conda) lacks.
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
# For tests/python (the interpreter the module is built for).
set(PETUNE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "")

set(PETUNE_PYTHON_INSTALL_DIR
    lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE STRING "Where `cmake --install` puts the package petune (relative to the prefix)")
set(PETUNE_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python/petune)

# NO_EXTRAS: no LTO (the module is a thin layer over the static libraries).
pybind11_add_module(petune_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(petune_python PROPERTIES OUTPUT_NAME _petune
                      LIBRARY_OUTPUT_DIRECTORY ${PETUNE_PYTHON_BUILD_DIR})
target_link_libraries(petune_python PRIVATE petune::tuning petune::codegen petune::design petune::io petune::theory petune::core
                      petune_warnings)
target_compile_definitions(petune_python PRIVATE PETUNE_VERSION="${PROJECT_VERSION}")

# The pure-Python part, next to the extension (copied again when it changes).
set(_petune_python_sources __init__.py)
foreach(f IN LISTS _petune_python_sources)
  configure_file(petune/${f} ${PETUNE_PYTHON_BUILD_DIR}/${f} COPYONLY)
  install(FILES petune/${f} DESTINATION ${PETUNE_PYTHON_INSTALL_DIR}/petune)
endforeach()
install(TARGETS petune_python LIBRARY DESTINATION ${PETUNE_PYTHON_INSTALL_DIR}/petune)
