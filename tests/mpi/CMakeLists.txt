# The MPI evaluator (PETUNE_WITH_MPI): the message codec, and mpirun runs of
# the petune executable against threaded ones (mpi_runs.sh says what).
petune_add_test(test_mpi_codec test_mpi_codec.cpp)
target_link_libraries(test_mpi_codec PRIVATE petune::mpi)

foreach(case matches faults lost)
  add_test(NAME MpiRuns.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_runs.sh $<TARGET_FILE:petune>
                   ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/runs
                   ${case})
  # Each run takes 2 of the 2 cores (3 ranks): not beside other tests.
  set_tests_properties(MpiRuns.${case} PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS mpi)
endforeach()
