# cmake -DPETUNE_EXE=... -DKIND=bash-completion|man -DOUTPUT=FILE -P generate.cmake
# Writes `petune --generate KIND` to FILE (through a temporary file, so that a
# failed run leaves no partial output for the build to take as up to date).
execute_process(COMMAND ${PETUNE_EXE} --generate ${KIND}
                OUTPUT_FILE ${OUTPUT}.tmp
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  file(REMOVE ${OUTPUT}.tmp)
  message(FATAL_ERROR "petune --generate ${KIND} failed (${status})")
endif()
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
