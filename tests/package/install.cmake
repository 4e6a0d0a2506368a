# cmake -DBUILD_DIR=... -DPREFIX=... -DLIBDIR=lib -P install.cmake: a fresh install of the
# build into PREFIX (what `cmake --install BUILD --prefix PREFIX` does).
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed (${rc})")
endif()
foreach(f ${LIBDIR}/cmake/petune/petuneConfig.cmake ${LIBDIR}/cmake/petune/petuneConfigVersion.cmake
          ${LIBDIR}/pkgconfig/petune.pc bin/petune include/petune/core/simulator.hpp
          share/petune/examples/paper/problem.json)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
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
