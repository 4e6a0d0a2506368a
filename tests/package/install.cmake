# cmake -DBUILD_DIR=... -DPREFIX=... -DLIBDIR=lib -P install.cmake: a fresh install of the
# build into PREFIX (what `cmake --install BUILD --prefix PREFIX` does).
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed (${rc})")
endif()
foreach(f ${LIBDIR}/cmake/petune/petuneConfig.cmake ${LIBDIR}/cmake/petune/petuneConfigVersion.cmake
          ${LIBDIR}/pkgconfig/petune.pc bin/petune include/petune/petune.hpp include/petune/core/simulator.hpp
          share/petune/examples/paper/problem.json)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
# The installed headers are self-contained: every petune header they include
# is installed too (none is internal), so the API compiles from the prefix.
file(GLOB_RECURSE headers RELATIVE ${PREFIX}/include ${PREFIX}/include/petune/*.hpp)
foreach(h ${headers})
  if(h MATCHES "/internal/")
    message(FATAL_ERROR "internal header installed: ${h}")
  endif()
  file(STRINGS ${PREFIX}/include/${h} includes REGEX "^#include \"petune/")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS ${PREFIX}/include/${included})
      message(FATAL_ERROR "${h} includes ${included}, which is not installed")
    endif()
  endforeach()
endforeach()
# petune.pc: valid, and every package it requires is there.
find_program(PKG_CONFIG pkg-config REQUIRED)
foreach(query --validate "--libs;--static")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${PREFIX}/${LIBDIR}/pkgconfig
                          ${PKG_CONFIG} --print-errors ${query} petune
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE errors)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pkg-config ${query} petune: ${errors}")
  endif()
endforeach()
if(NOT out MATCHES "-L${PREFIX}/${LIBDIR}/pkgconfig/\\.\\./\\.\\./${LIBDIR} -lpetune_tuning")
  message(FATAL_ERROR "pkg-config --libs petune: ${out}")
endif()
