# `cmake --install`: the libraries with their headers, exported as petune::
# targets (petuneConfig.cmake, find_package(petune)), petune.pc, the
# executable, the Python module and the docs. docs/library.md.
include(CMakePackageConfigHelpers)

set(PETUNE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/petune CACHE STRING
    "Where petuneConfig.cmake is installed (relative to the prefix)")
set(_petune_libraries petune_core petune_io petune_theory petune_objectives)
set(_petune_include_dirs core/include/ core/io/include/ core/theory/include/ objectives/include/)
if(PETUNE_BUILD_TUNING)
  list(APPEND _petune_libraries petune_tuning)
  list(APPEND _petune_include_dirs tuning/include/)
  install(TARGETS petune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(TARGETS ${_petune_libraries} EXPORT petuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir IN LISTS _petune_include_dirs)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT petuneTargets NAMESPACE petune:: DESTINATION ${PETUNE_CMAKE_DIR})

set(PETUNE_EXAMPLES_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/petune/examples)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/petuneConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/petuneConfig.cmake
                              INSTALL_DESTINATION ${PETUNE_CMAKE_DIR}
                              PATH_VARS PETUNE_EXAMPLES_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/petuneConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/petuneConfig.cmake
              ${PROJECT_BINARY_DIR}/petuneConfigVersion.cmake
        DESTINATION ${PETUNE_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own place, so that
# `cmake --install --prefix P` to any P gives a correct file.
if(PETUNE_BUILD_TUNING)
  set(PETUNE_PC_LIBS "-lpetune_tuning -lpetune_objectives -lpetune_io -lpetune_theory -lpetune_core")
  set(PETUNE_PC_REQUIRES_PRIVATE "nlopt sqlite3")
  set(PETUNE_PC_LIBS_PRIVATE "")
  if(PETUNE_WITH_IPOPT)
    string(APPEND PETUNE_PC_REQUIRES_PRIVATE " ipopt")
  endif()
  if(PETUNE_WITH_PAGMO)
    string(APPEND PETUNE_PC_LIBS_PRIVATE " -lpagmo -lboost_serialization")
  endif()
  if(PETUNE_WITH_CERES)
    string(APPEND PETUNE_PC_LIBS_PRIVATE " -lceres -lglog")
  endif()
  string(APPEND PETUNE_PC_LIBS_PRIVATE " -pthread")
else()
  set(PETUNE_PC_LIBS "-lpetune_objectives -lpetune_io -lpetune_theory -lpetune_core")
  set(PETUNE_PC_REQUIRES_PRIVATE "")
  set(PETUNE_PC_LIBS_PRIVATE "")
endif()
file(RELATIVE_PATH PETUNE_PC_PREFIX /_/${CMAKE_INSTALL_LIBDIR}/pkgconfig /_)
string(REGEX REPLACE "/$" "" PETUNE_PC_PREFIX "${PETUNE_PC_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/petune.pc.in ${PROJECT_BINARY_DIR}/petune.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/petune.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples DESTINATION ${CMAKE_INSTALL_DATADIR}/petune)
