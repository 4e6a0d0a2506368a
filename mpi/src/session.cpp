#include "petune/mpi/session.hpp"

#include <mpi.h>
#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <functional>
#include <thread>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/mpi/codec.hpp"
#include "petune/tuning/simulation_problem.hpp"

namespace petune::mpi {

namespace {

// MPI_Comm_rank and MPI_Finalize are called by their profiling names
// (PMPI_*, the same functions): Debian's sequential MUMPS, which Ipopt
// brings into the petune executable, exports stubs of MPI_Init,
// MPI_Comm_rank, MPI_Finalize and MPI_Wtime that come before Open MPI's in
// the symbol lookup (every rank was rank 0 and MPI was never finalised).

// Message tags. A run's messages: each worker's hello (its fingerprint, or
// that it failed before the run), work (index, x) and its result (index,
// kind, detail or message), and stop.
constexpr int kTagHello = 1;
constexpr int kTagWork = 2;
constexpr int kTagResult = 3;
constexpr int kTagStop = 4;

// The kinds of a hello and of a result.
constexpr std::uint64_t kOk = 0;
constexpr std::uint64_t kFailed = 1;
constexpr std::uint64_t kCancelled = 2;

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void Send(const Bytes& data, int to, int tag) {
  // MPI_Send takes a non-const buffer in old MPI headers; it only reads it.
  MPI_Send(const_cast<std::uint8_t*>(data.data()), static_cast<int>(data.size()), MPI_BYTE, to, tag,
           MPI_COMM_WORLD);
}

// Sleeps between two looks for a message or a completion: first 10 us, then
// twice the pause each time up to `poll` s (a fast answer is seen at once, a
// long wait wakes rarely).
class Backoff {
 public:
  explicit Backoff(double poll) : most_(std::max(poll, 1e-6)), pause_(std::min(1e-5, most_)) {}
  void Wait() {
    std::this_thread::sleep_for(std::chrono::duration<double>(pause_));
    pause_ = std::min(2 * pause_, most_);
  }

 private:
  double most_, pause_;
};

// Waits for a message from `source` (or MPI_ANY_SOURCE) with `tag` (or
// MPI_ANY_TAG); false when `stop` returned true or `deadline` passed first.
bool Receive(int source, int tag, double poll, const std::function<bool()>& stop,
             Clock::time_point deadline, Bytes* data, MPI_Status* status) {
  Backoff backoff(poll);
  for (;;) {
    // Before any MPI call: over TCP, Open MPI's progress engine stops inside
    // MPI_Iprobe (printing its own message) once it sees a dead peer's
    // socket closed, and rank 0 would never come back to write its outputs.
    if (stop && stop()) return false;
    int flag = 0;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status);
    if (flag) {
      int count = 0;
      MPI_Get_count(status, MPI_BYTE, &count);
      data->assign(static_cast<std::size_t>(count), 0);
      MPI_Recv(data->data(), count, MPI_BYTE, status->MPI_SOURCE, status->MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      return true;
    }
    if (Clock::now() > deadline) return false;
    backoff.Wait();
  }
}

// Only the cancel flag stops the wait.
std::function<bool()> Flag(const std::atomic<bool>* cancel) {
  if (cancel == nullptr) return {};
  return [cancel] { return cancel->load(); };
}

// This process's kernel and PID namespace: two ranks with the same identity
// see each other's process ids (the same node, the same container), so
// rank 0 can watch such a worker's process.
std::string ProcessSpace() {
  std::ifstream boot("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(boot, id);
  char ns[128] = {};
  const ssize_t n = readlink("/proc/self/ns/pid", ns, sizeof ns - 1);
  if (id.empty() || n <= 0) return "";
  return id + "/" + std::string(ns, static_cast<std::size_t>(n));
}

constexpr Clock::time_point kNever = Clock::time_point::max();

tuning::EvaluationDetail EvaluateTimed(const tuning::TuningProblem& problem,
                                       const tuning::Vector& x) {
  const auto start = Clock::now();
  tuning::EvaluationDetail d = problem.Evaluate(x);
  d.wall_time = Since(start);
  return d;
}

}  // namespace

bool LaunchedByMpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

Session::Session(SessionOptions options) : options_(std::move(options)) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) throw Error("MPI: already initialised (one Session per process)");
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw Error("MPI: MPI_Init_thread failed");
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  busy_.assign(static_cast<std::size_t>(size_), 0);
  sent_at_.assign(static_cast<std::size_t>(size_), Clock::time_point{});
  pid_.assign(static_cast<std::size_t>(size_), 0);
  pidfd_.assign(static_cast<std::size_t>(size_), -1);
  lost_.assign(static_cast<std::size_t>(size_), 0);
}

Session::~Session() {
  try {
    Shutdown();
  } catch (...) {
    // A destructor must not throw; MPI's own errors abort the job anyway.
  }
  for (const int fd : pidfd_)
    if (fd >= 0) close(fd);
  PMPI_Finalize();
}

Bytes Session::Hello(std::uint64_t kind) const {
  // The worker's process id and process space: rank 0 watches the process
  // of a worker it can see (LostWorker).
  Bytes hello;
  PutU64(kind, &hello);
  PutU64(Fingerprint(options_.fingerprint), &hello);
  PutU64(static_cast<std::uint64_t>(getpid()), &hello);
  PutString(ProcessSpace(), &hello);
  return hello;
}

void Session::Watch(int rank, std::uint64_t pid, const std::string& space) {
  const auto r = static_cast<std::size_t>(rank);
  if (space.empty() || space != ProcessSpace() || pid == 0 || pidfd_[r] >= 0) return;
  pid_[r] = static_cast<pid_t>(pid);
#ifdef SYS_pidfd_open
  // A pidfd cannot name another process once this one has ended (a pid can
  // be reused); kernels before 5.3 fall back to kill(pid, 0).
  pidfd_[r] = static_cast<int>(syscall(SYS_pidfd_open, pid_[r], 0));
#endif
}

bool Session::Gone(int rank) {
  const auto i = static_cast<std::size_t>(rank);
  if (lost_[i]) return true;
  if (pid_[i] == 0) return false;  // not watched
  bool gone = false;
  if (pidfd_[i] >= 0) {
    pollfd p{pidfd_[i], POLLIN, 0};
    gone = poll(&p, 1, 0) > 0;  // readable once the process has ended
  } else {
    gone = kill(pid_[i], 0) != 0 && errno == ESRCH;
  }
  if (gone) lost_[i] = 1;
  return gone;
}

int Session::LostWorker() {
  for (int r = 1; r < size_; ++r)
    if (Gone(r)) return r;
  return 0;
}

bool Session::SendToWorker(const Bytes& data, int to, int tag, TimePoint deadline,
                           const std::function<bool()>& stop) {
  // Not MPI_Send: a blocking send to a worker that died never returns (seen
  // with shared memory), and rank 0 would neither write its outputs nor see
  // Ctrl-C. `stop` and Gone(to) are asked before every MPI call (Receive
  // says why). The buffer of a send given up on stays allocated (MPI may
  // still read it) until the job ends.
  const auto give_up = [&] { return Gone(to) || (stop && stop()) || Clock::now() > deadline; };
  if (give_up()) return false;
  auto buffer = std::make_unique<Bytes>(data);
  MPI_Request request;
  MPI_Isend(buffer->data(), static_cast<int>(buffer->size()), MPI_BYTE, to, tag, MPI_COMM_WORLD,
            &request);
  Backoff backoff(options_.poll_interval);
  for (;;) {
    int done = 0;
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return true;
    if (give_up()) {
      MPI_Request_free(&request);
      abandoned_.push_back(std::move(buffer));
      return false;
    }
    backoff.Wait();
  }
}

void Session::NoteLost(int rank) {
  failure_ = "MPI rank " + std::to_string(rank) + " (pid " +
             std::to_string(static_cast<long long>(pid_[static_cast<std::size_t>(rank)])) +
             ") has ended during the run (killed or crashed); the run stops";
}

void Session::Shutdown() {
  if (rank_ != 0) {
    // This worker failed before the run started (its own message says
    // why): rank 0 must not wait for it.
    if (!attached_) Send(Hello(kFailed), 0, kTagHello);
    return;
  }
  if (stopped_) return;
  stopped_ = true;
  // A hung or lost worker never answers nor sees a stop, and MPI_Finalize
  // would wait for it: end the job (the outputs are written by now).
  if (!failure_.empty()) MPI_Abort(MPI_COMM_WORLD, 1);
  // Results still in flight (a batch interrupted by a signal) are received
  // and dropped: a worker blocked sending a large one would never see stop.
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options_.drain_timeout));
  for (int r = 1; r < size_; ++r) {
    while (busy_[static_cast<std::size_t>(r)]) {
      Bytes msg;
      MPI_Status status;
      const auto gone = [this, r] { return Gone(r); };
      if (!Receive(r, kTagResult, options_.poll_interval, gone, deadline, &msg, &status))
        MPI_Abort(MPI_COMM_WORLD, 1);  // a worker that never answers: end the job
      busy_[static_cast<std::size_t>(r)] = 0;
    }
  }
  const Bytes none;
  for (int r = 1; r < size_; ++r)
    if (!SendToWorker(none, r, kTagStop, deadline, {})) MPI_Abort(MPI_COMM_WORLD, 1);
}

bool Session::Attach(const tuning::TuningProblem& problem) {
  problem_ = &problem;
  const std::uint64_t fingerprint = Fingerprint(options_.fingerprint);
  if (rank_ != 0) {
    Send(Hello(kOk), 0, kTagHello);
    attached_ = true;
    Serve(problem);
    return false;
  }
  attached_ = true;
  std::string error;
  for (int k = 1; k < size_; ++k) {
    Bytes msg;
    MPI_Status status;
    if (!Receive(MPI_ANY_SOURCE, kTagHello, options_.poll_interval, Flag(options_.cancel), kNever,
                 &msg, &status))
      // Nothing was evaluated or journalled yet: a plain error, no resume.
      throw Error("interrupted while waiting for the MPI workers");
    std::size_t pos = 0;
    const std::uint64_t kind = GetU64(msg, &pos);
    const std::uint64_t theirs = GetU64(msg, &pos);
    const std::uint64_t pid = GetU64(msg, &pos);
    Watch(status.MPI_SOURCE, pid, GetString(msg, &pos));
    const std::string rank = "MPI rank " + std::to_string(status.MPI_SOURCE);
    if (!error.empty()) continue;
    if (kind != kOk)
      error = rank + " failed before the run started (its own message says why)";
    else if (theirs != fingerprint)
      error = rank + " read another command line or other input files than rank 0";
  }
  if (!error.empty()) throw Error(error);
  attached_at_ = Clock::now();
  return true;
}

void Session::Serve(const tuning::TuningProblem& problem) {
  for (;;) {
    Bytes msg;
    MPI_Status status;
    Receive(0, MPI_ANY_TAG, options_.poll_interval, {}, kNever, &msg, &status);
    if (status.MPI_TAG == kTagStop) return;
    if (status.MPI_TAG != kTagWork) continue;
    std::size_t pos = 0;
    const std::uint64_t index = GetU64(msg, &pos);
    const std::uint64_t n = GetU64(msg, &pos);
    tuning::Vector x(n);
    for (double& v : x) v = GetDouble(msg, &pos);
    Bytes reply;
    PutU64(index, &reply);
    try {
      const tuning::EvaluationDetail d = EvaluateTimed(problem, x);
      PutU64(kOk, &reply);
      EncodeDetail(d, &reply);
    } catch (const Cancelled& e) {
      PutU64(kCancelled, &reply);
      PutString(e.what(), &reply);
    } catch (const std::exception& e) {
      PutU64(kFailed, &reply);
      PutString(e.what(), &reply);
    }
    Send(reply, 0, kTagResult);
  }
}

double Session::ResultTimeout() const {
  if (options_.result_timeout > 0) return options_.result_timeout;
  // Only a simulation problem has a spec with a time limit.
  const auto* simulation = dynamic_cast<const tuning::SimulationProblem*>(problem_);
  const double limit = simulation == nullptr ? 0.0 : simulation->spec().evaluation_time_limit;
  return limit > 0 ? 2 * limit + 5 : 0.0;
}

bool Session::StopNow() {
  // A worker that has ended (LostWorker) stops the run as Ctrl-C does: the
  // work in flight is not journalled, the outputs are written, failure()
  // names it.
  const int lost = LostWorker();
  if (lost != 0) NoteLost(lost);
  return lost != 0 || (options_.cancel != nullptr && options_.cancel->load());
}

void Session::Dispatch(int to, std::uint64_t index, const tuning::Vector& x) {
  Bytes work;
  PutU64(index, &work);
  PutU64(x.size(), &work);
  for (double v : x) PutDouble(v, &work);
  if (!SendToWorker(work, to, kTagWork, kNever, [this] { return StopNow(); })) {
    if (Gone(to) && failure_.empty()) NoteLost(to);
    throw Cancelled("interrupted");  // the results in flight are dropped at Shutdown
  }
  busy_[static_cast<std::size_t>(to)] = 1;
  sent_at_[static_cast<std::size_t>(to)] = Clock::now();
  stats_.bytes_sent += static_cast<std::int64_t>(work.size());
  ++stats_.evaluations;
}

void Session::ReceiveResult(Bytes* msg, std::size_t* pos, std::uint64_t* index,
                            std::uint64_t* kind) {
  // Until the oldest work in flight is overdue.
  const double timeout = ResultTimeout();
  const auto timeout_duration =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  Clock::time_point deadline = kNever;
  int oldest = 0;
  if (timeout > 0)
    for (int r = 1; r < size_; ++r)
      if (busy_[static_cast<std::size_t>(r)] &&
          sent_at_[static_cast<std::size_t>(r)] + timeout_duration < deadline) {
        deadline = sent_at_[static_cast<std::size_t>(r)] + timeout_duration;
        oldest = r;
      }
  MPI_Status status;
  if (!Receive(
          MPI_ANY_SOURCE, kTagResult, options_.poll_interval, [this] { return StopNow(); },
          deadline, msg, &status)) {
    if (failure_.empty() && (options_.cancel == nullptr || !options_.cancel->load())) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "MPI rank %d has not answered an evaluation for %.3g s (hung? the limit is "
                    "2 x the spec's evaluation_time_limit + 5 s); the run stops",
                    oldest, timeout);
      failure_ = text;
    }
    throw Cancelled("interrupted");  // the results in flight are dropped at Shutdown
  }
  busy_[static_cast<std::size_t>(status.MPI_SOURCE)] = 0;
  stats_.bytes_received += static_cast<std::int64_t>(msg->size());
  *pos = 0;
  *index = GetU64(*msg, pos);
  *kind = GetU64(*msg, pos);
  last_source_ = status.MPI_SOURCE;
}

std::vector<tuning::EvaluationDetail> Session::Evaluate(const std::vector<tuning::Vector>& xs) {
  if (problem_ == nullptr || rank_ != 0) throw Error("MPI: Evaluate before Attach, or on a worker");
  const auto start = Clock::now();
  const std::size_t n = xs.size();
  std::vector<tuning::EvaluationDetail> out(n);
  if (size_ == 1) {
    for (std::size_t i = 0; i < n; ++i) out[i] = EvaluateTimed(*problem_, xs[i]);
    stats_.evaluations += static_cast<std::int64_t>(n);
    stats_.batch_time += Since(start);
    stats_.run_time = Since(attached_at_);
    return out;
  }
  // The error of each failed evaluation (kind, message); the lowest index's
  // is thrown once the batch is complete, as ThreadPool::ParallelFor does.
  std::vector<std::pair<std::uint64_t, std::string>> errors(n, {kOk, ""});
  std::size_t next = 0, done = 0;
  for (int r = 1; r < size_ && next < n; ++r, ++next) Dispatch(r, next, xs[next]);
  while (done < n) {
    Bytes msg;
    std::size_t pos = 0;
    std::uint64_t index = 0, kind = 0;
    ReceiveResult(&msg, &pos, &index, &kind);
    if (index >= n) throw Error("MPI: a result for no evaluation of the batch");
    if (kind == kOk) {
      out[index] = DecodeDetail(msg, &pos);
      stats_.busy_time += out[index].wall_time;
    } else {
      errors[index] = {kind, GetString(msg, &pos)};
    }
    ++done;
    if (next < n) {
      Dispatch(last_source_, next, xs[next]);
      ++next;
    }
  }
  stats_.batch_time += Since(start);
  stats_.run_time = Since(attached_at_);
  for (const auto& [kind, message] : errors) {
    if (kind == kCancelled) throw Cancelled(message);
    if (kind == kFailed) throw Error(message);
  }
  return out;
}

void Session::Submit(const tuning::StreamWork& work) {
  if (problem_ == nullptr || rank_ != 0) throw Error("MPI: Submit before Attach, or on a worker");
  if (size_ == 1) {
    tuning::StreamResult r;
    r.ticket = work.ticket;
    try {
      r.detail = EvaluateTimed(*problem_, work.x);
    } catch (...) {
      r.error = std::current_exception();
    }
    ++stats_.evaluations;
    inline_results_.push_back(std::move(r));
    return;
  }
  for (int r = 1; r < size_; ++r)
    if (!busy_[static_cast<std::size_t>(r)]) {
      Dispatch(r, static_cast<std::uint64_t>(work.ticket), work.x);
      return;
    }
  throw Error("MPI: Submit with every worker busy");
}

tuning::StreamResult Session::Wait() {
  tuning::StreamResult r;
  if (!inline_results_.empty()) {
    r = std::move(inline_results_.front());
    inline_results_.erase(inline_results_.begin());
    stats_.run_time = Since(attached_at_);
    return r;
  }
  Bytes msg;
  std::size_t pos = 0;
  std::uint64_t index = 0, kind = 0;
  ReceiveResult(&msg, &pos, &index, &kind);
  r.ticket = static_cast<std::int64_t>(index);
  if (kind == kOk) {
    r.detail = DecodeDetail(msg, &pos);
    stats_.busy_time += r.detail.wall_time;
  } else if (kind == kCancelled) {
    r.error = std::make_exception_ptr(Cancelled(GetString(msg, &pos)));
  } else {
    r.error = std::make_exception_ptr(Error(GetString(msg, &pos)));
  }
  stats_.run_time = Since(attached_at_);
  return r;
}

}  // namespace petune::mpi
