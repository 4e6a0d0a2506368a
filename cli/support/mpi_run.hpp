// petune tune / pareto under mpirun or srun (docs/cluster.md). Every rank
// runs the same command; MpiRun says which one this process is: rank 0 runs
// the command as without MPI, with its evaluations on the other ranks
// (backend()); a worker (worker()) builds the same run, serves its
// evaluations and writes nothing. Without PETUNE_WITH_MPI, or when no MPI
// launcher started the process, it does nothing.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "petune/search/evaluator.hpp"

namespace petune::mpi {
class Session;
}

namespace petune::cli {

class MpiRun {
 public:
  // `files`: the inputs besides the problem and the spec (pareto's
  // --initial); their bytes and the arguments are the run's fingerprint,
  // which every worker must share with rank 0.
  MpiRun(const std::string& command, const SearchArgs& args,
         const std::vector<std::string>& files = {});
  ~MpiRun();
  MpiRun(const MpiRun&) = delete;
  MpiRun& operator=(const MpiRun&) = delete;

  bool worker() const { return rank_ > 0; }
  // Where the evaluations go: null (the thread pool) without MPI or with
  // one rank.
  tuning::BatchBackend* backend() const;
  // One line for stderr at the end of rank 0's run ("" without MPI or with
  // one rank): ranks, evaluations handed out, bytes per evaluation each way,
  // evaluation and idle worker time per evaluation, evaluations per second
  // inside batches (docs/cluster.md's scaling model reads these).
  std::string Summary() const;
  // Why the run stopped early on MPI's side ("" when it did not): a worker
  // taken as hung (mpi::SessionOptions::result_timeout).
  std::string Failure() const;

 private:
  std::unique_ptr<mpi::Session> session_;
  int rank_ = 0;
};

}  // namespace petune::cli
