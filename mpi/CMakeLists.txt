# petune::mpi — the MPI batch evaluator of petune tune and pareto
# (docs/cluster.md). Built when PETUNE_WITH_MPI is on; only the petune
# executable links it (and its tests).
add_library(petune_mpi src/session.cpp src/codec.cpp)
add_library(petune::mpi ALIAS petune_mpi)
target_include_directories(petune_mpi PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(petune_mpi PUBLIC petune::tuning nlohmann_json::nlohmann_json
                      PRIVATE MPI::MPI_C $<BUILD_INTERFACE:petune_warnings>)
# The C API only: Open MPI's deprecated C++ bindings stay out (and their
# warnings with them).
target_compile_definitions(petune_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
