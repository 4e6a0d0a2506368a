// MPI evaluation for petune tune and pareto (docs/cluster.md): every rank
// builds the same run from the same command line; rank 0 runs the method,
// owns the journal and writes the outputs, and hands the evaluations of each
// batch one at a time to whichever worker rank is idle (evaluation costs
// differ 10x between designs); ranks 1..K-1 only evaluate. Results come back
// in input order and are the workers' own bytes (codec.hpp), so a run is
// bit-identical to a threaded one. Rank 0 evaluates nothing itself while
// there are workers (it would delay the hand-out); with one rank it
// evaluates the batch in order.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "petune/mpi/codec.hpp"
#include "petune/search/evaluator.hpp"

namespace petune::mpi {

// Whether an MPI launcher started this process (mpirun / mpiexec of Open
// MPI, or srun through PMI/PMIx): only then does petune initialise MPI, so
// a plain `petune tune` behaves exactly as without MPI.
bool LaunchedByMpi();

struct SessionOptions {
  // Equal on every rank for the same run (the command line and the inputs'
  // bytes): a worker whose differs fails the run at Attach, before any
  // evaluation, rather than computing another problem.
  std::string fingerprint;
  // The SIGINT/SIGTERM flag: rank 0 stops waiting for results and Evaluate
  // throws petune::Cancelled (the batch is not journalled).
  const std::atomic<bool>* cancel = nullptr;
  // s between two looks for a message at most while waiting (from 10 us,
  // doubling). A blocking MPI_Recv would spin a core, which an
  // oversubscribed node (more ranks than cores) cannot spare; 1 ms delays a
  // result by 0.5 ms on average against evaluations of 20 ms and more.
  double poll_interval = 1e-3;
  // s rank 0 waits, once the run ends, for the results still in flight
  // before it gives up on the workers (MPI_Abort).
  double drain_timeout = 30.0;
  // s a worker may take to answer one evaluation before rank 0 takes it as
  // hung (stopped, deadlocked, swapping): Evaluate then throws
  // petune::Cancelled with failure() saying which rank, so the run ends as
  // an interrupted one (outputs written, the journal holds every batch
  // before this one, --resume continues) and the job is aborted at
  // shutdown. <= 0: from the spec's evaluation_time_limit, 2 x it + 5 s
  // (that limit bounds a simulation, not the decoding and certification
  // around it); no limit when the spec sets none.
  double result_timeout = 0.0;
};

// What rank 0 measured (for docs/cluster.md's scaling model).
struct SessionStats {
  std::int64_t evaluations = 0;     // handed out
  std::int64_t bytes_sent = 0;      // work messages
  std::int64_t bytes_received = 0;  // result messages
  double busy_time = 0.0;           // s of worker evaluation (sum of wall_time)
  double batch_time = 0.0;          // s spent inside Evaluate
  double run_time = 0.0;            // s from Attach to the end of the last Evaluate
};

class Session final : public tuning::BatchBackend {
 public:
  // MPI_Init_thread (MPI_THREAD_SERIALIZED); petune::Error when MPI is
  // already initialised or refuses.
  explicit Session(SessionOptions options);
  // Rank 0: collects the results in flight and tells every worker to stop.
  // Every rank: MPI_Finalize.
  ~Session() override;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Rank 0: waits until every worker has built the same problem (its
  // fingerprint) and returns true; petune::Error naming the rank when one
  // failed or differs, or when interrupted (options.cancel) while waiting.
  // Worker: serves evaluations until rank 0 stops it, returns false.
  bool Attach(const tuning::TuningProblem& problem) override;
  std::vector<tuning::EvaluationDetail> Evaluate(const std::vector<tuning::Vector>& xs) override;
  // Asynchronous evaluation: one slot per worker rank (one, evaluated on
  // rank 0 itself, without workers). Faults stop the run as in Evaluate.
  int Slots() const override { return size_ > 1 ? size_ - 1 : 1; }
  void Submit(const tuning::StreamWork& work) override;
  tuning::StreamResult Wait() override;
  const SessionStats& stats() const { return stats_; }
  // Why rank 0 stopped waiting for a worker ("" unless one was taken as hung
  // or has ended).
  const std::string& failure() const { return failure_; }

 private:
  using TimePoint = std::chrono::steady_clock::time_point;
  void Serve(const tuning::TuningProblem& problem);
  void Shutdown();
  double ResultTimeout() const;
  // A worker's hello: kind, fingerprint, process id, process space.
  Bytes Hello(std::uint64_t kind) const;
  // Rank 0: watch the process of worker `rank` when it is in rank 0's own
  // process space (the same node and PID namespace).
  void Watch(int rank, std::uint64_t pid, const std::string& space);
  // Rank 0: whether worker `rank`'s process has ended (marked lost; false
  // when it is not watched).
  bool Gone(int rank);
  // Rank 0: the first watched worker whose process has ended, or 0. Open MPI ends the job about 2 s
  // after a rank dies (SIGTERM after 1 s, SIGKILL after 2 s), and a message to a dead rank may wait
  // for ever: rank 0 must notice at once.
  int LostWorker();
  void NoteLost(int rank);
  // Rank 0: whether the run must stop (a worker has ended: noted; Ctrl-C).
  bool StopNow();
  // Rank 0: hands (index, x) to idle worker `to`; Cancelled when it cannot.
  void Dispatch(int to, std::uint64_t index, const tuning::Vector& x);
  // Rank 0: the next result from any worker (index, kind, then the detail
  // or message in `msg` from `pos`); Cancelled when the run must stop or
  // the oldest work is overdue (failure() says which).
  void ReceiveResult(Bytes* msg, std::size_t* pos, std::uint64_t* index, std::uint64_t* kind);
  // Rank 0: sends without blocking for ever; false when `to` has ended,
  // when `stop` returns true (another worker has ended, Ctrl-C) or after
  // `deadline`.
  bool SendToWorker(const Bytes& data, int to, int tag, TimePoint deadline,
                    const std::function<bool()>& stop);
  SessionOptions options_;
  int rank_ = 0, size_ = 1;
  bool attached_ = false, stopped_ = false;
  const tuning::TuningProblem* problem_ = nullptr;
  std::vector<int> busy_;                                       // per rank: 1 while a result is due
  std::vector<std::chrono::steady_clock::time_point> sent_at_;  // per rank: its work's dispatch
  std::vector<pid_t> pid_;                                      // per rank: its pid if watched
  std::vector<int> pidfd_;                                      // per rank: a pidfd of it, or -1
  std::vector<int> lost_;                                       // per rank: 1 once it has ended
  std::vector<std::unique_ptr<Bytes>> abandoned_;               // sends given up on
  std::string failure_;
  std::vector<tuning::StreamResult> inline_results_;
  int last_source_ = 0;  // the worker of the last result received  // Submit without workers
  std::chrono::steady_clock::time_point attached_at_;
  SessionStats stats_;
};

}  // namespace petune::mpi
