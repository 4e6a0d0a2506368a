// tune and pareto under mpirun (PETUNE_WITH_MPI): rank 0 hands the
// evaluations to the other ranks (petune::mpi::Session).
#include "mpi_run.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "petune/mpi/session.hpp"

namespace petune::cli {

namespace {

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Fingerprint(const std::string& command, const SearchArgs& args,
                        const std::vector<std::string>& files) {
  // Every argument that shapes the run, then every input file's bytes (a
  // node with another copy of a file fails the run instead of computing
  // another problem). --out is rank 0's only.
  std::string text = command;
  const auto add = [&text](const std::string& item) {
    text += '\n';
    text += item;
  };
  add(args.problem.file);
  for (const std::string& s : args.problem.sets) add(s);
  add(args.spec);
  add(std::to_string(args.seed));
  add(std::to_string(args.budget));
  add(args.resume ? "resume" : "new");
  for (const std::string& f : files) add(f);
  add(FileBytes(args.problem.file));
  add(FileBytes(args.spec));
  for (const std::string& f : files) add(FileBytes(f));
  return text;
}

}  // namespace

MpiRun::MpiRun(const std::string& command, const SearchArgs& args,
               const std::vector<std::string>& files) {
  RefuseSrunTasksWithoutMpi(command, true);
  if (!mpi::LaunchedByMpi()) return;
  mpi::SessionOptions options;
  options.fingerprint = Fingerprint(command, args, files);
  options.cancel = SigintScope::Flag();
  session_ = std::make_unique<mpi::Session>(std::move(options));
  rank_ = session_->rank();
}

MpiRun::~MpiRun() = default;

tuning::BatchBackend* MpiRun::backend() const {
  return session_ != nullptr && session_->size() > 1 ? session_.get() : nullptr;
}

std::string MpiRun::Summary() const {
  if (session_ == nullptr || session_->size() < 2) return "";
  const mpi::SessionStats& s = session_->stats();
  const double n = s.evaluations > 0 ? static_cast<double>(s.evaluations) : 1.0;
  const int workers = session_->size() - 1;
  // Rank 0's own time between batches (the method, the journal, progress)
  // is serial: the scaling model's s. Idle worker time per evaluation: what the hand-out costs
  // (messages, latency) plus the batches' tails (workers waiting for the slowest).
  const double idle = std::max(0.0, s.batch_time * workers - s.busy_time) / n;
  char line[400];
  std::snprintf(line, sizeof line,
                "MPI: %d ranks (%d evaluating), %lld evaluations, %.0f bytes out and %.0f back "
                "per evaluation, %.4f s evaluating and %.4f s idle per evaluation, %.1f eval/s "
                "in batches, rank 0 %.5f s per evaluation between them",
                session_->size(), workers, static_cast<long long>(s.evaluations),
                static_cast<double>(s.bytes_sent) / n, static_cast<double>(s.bytes_received) / n,
                s.busy_time / n, idle,
                s.batch_time > 0 ? static_cast<double>(s.evaluations) / s.batch_time : 0.0,
                std::max(0.0, s.run_time - s.batch_time) / n);
  return line;
}

std::string MpiRun::Failure() const { return session_ == nullptr ? "" : session_->failure(); }

}  // namespace petune::cli
