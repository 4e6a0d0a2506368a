// tune and pareto without MPI (PETUNE_WITH_MPI=OFF): every run is one
// process, its evaluations on the thread pool.
#include "mpi_run.hpp"

namespace petune::mpi {
class Session {};  // never made: the unique_ptr's deleter needs a complete type
}  // namespace petune::mpi
namespace petune::cli {

MpiRun::MpiRun(const std::string& command, const SearchArgs&, const std::vector<std::string>&) {
  RefuseSrunTasksWithoutMpi(command, false);
}
MpiRun::~MpiRun() = default;
tuning::BatchBackend* MpiRun::backend() const { return nullptr; }
std::string MpiRun::Summary() const { return ""; }
std::string MpiRun::Failure() const { return ""; }

}  // namespace petune::cli
