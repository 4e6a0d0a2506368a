// petune tune / pareto under mpirun or srun (docs/cluster.md). Every rank
// runs the same command; MpiRun says which one this process is: rank 0 runs
// the command as without MPI, with its evaluations on the other ranks
// (backend()); a worker (worker()) builds the same run, serves its
// evaluations and writes nothing. Without PETUNE_WITH_MPI, or when no MPI
// launcher started the process, it does nothing.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "petune/search/evaluator.hpp"

namespace petune::mpi {
class Session;
}

namespace petune::cli {

// srun started this process as one of several tasks of a step but through no
// MPI plugin (`srun --mpi=none`, the MpiDefault of many clusters; Debian's
// Open MPI has no PMI-2, so `--mpi=pmi2` fails in MPI_Init instead): the
// tasks would be independent copies of the whole run, all but one refused
// --out's lock, or racing for it on a filesystem without locks. Refused
// before anything is read (exit 2), by every task. `mpi_built`: whether this
// petune has MPI (PETUNE_WITH_MPI).
inline void RefuseSrunTasksWithoutMpi(const std::string& command, bool mpi_built) {
  const char* tasks = std::getenv("SLURM_STEP_NUM_TASKS");
  if (tasks == nullptr || std::atol(tasks) < 2) return;
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return;
  const char* rank = std::getenv("SLURM_PROCID");
  const std::string which = "task " + std::string(rank != nullptr ? rank : "?") + " of " +
                            std::string(tasks) + " of a Slurm step";
  const std::string alone = ": each task would run the whole " + command + " alone; ";
  if (!mpi_built)
    throw InputError("srun", which +
                                 ", but this petune is built without MPI (PETUNE_WITH_MPI=OFF)" +
                                 alone + "run one task (srun -n 1 ... --threads N)");
  throw InputError("srun", which +
                               ", but not started through MPI (no PMIx or PMI in the environment: "
                               "srun --mpi=none?)" +
                               alone +
                               "start the tasks with srun --mpi=pmix (docs/cluster.md) or run one "
                               "task (srun -n 1 ... --threads N)");
}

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
