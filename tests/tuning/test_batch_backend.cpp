// tuning::BatchBackend, the seam of the MPI evaluator (mpi/): Tune and
// RunPareto attach it to their problem before the journal opens, send every
// batch to it, and a process it makes a worker gets `served` and nothing
// else. A backend returning the problem's own evaluations gives the
// threaded run's results exactly.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "petune/core/paper_example.hpp"
#include "petune/search/evaluator.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::tuning {
namespace {

// Evaluates in this process, counting, like a worker pool of one; streamed
// points run on `slots` pretend workers whose results come back newest
// first (the order least like hand-out order).
class CountingBackend final : public BatchBackend {
 public:
  explicit CountingBackend(bool runs_method) : runs_method_(runs_method) {}
  bool Attach(const TuningProblem& problem) override {
    ++attached;
    problem_ = &problem;
    return runs_method_;
  }
  std::vector<EvaluationDetail> Evaluate(const std::vector<Vector>& xs) override {
    ++batches;
    std::vector<EvaluationDetail> out;
    for (const Vector& x : xs) out.push_back(problem_->Evaluate(x));
    evaluations += static_cast<int>(xs.size());
    return out;
  }
  int Slots() const override { return slots; }
  void Submit(const StreamWork& work) override {
    ASSERT_LT(static_cast<int>(in_flight_.size()), slots) << "more in flight than slots";
    in_flight_.push_back(work);
    ++streamed;
  }
  StreamResult Wait() override {
    StreamResult r;
    r.ticket = in_flight_.back().ticket;
    r.detail = problem_->Evaluate(in_flight_.back().x);
    in_flight_.pop_back();
    ++evaluations;
    return r;
  }
  int attached = 0, batches = 0, evaluations = 0, streamed = 0, slots = 3;

 private:
  std::vector<StreamWork> in_flight_;
  bool runs_method_;
  const TuningProblem* problem_ = nullptr;
};

// The same evaluations, in the same order.
template <typename History>
void ExpectSameEvaluations(const History& a, const History& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x) << i;
    EXPECT_EQ(a[i].detail.fitness, b[i].detail.fitness) << i;
  }
}

TuningSpec RandomSpec(const Problem& p, const char* objective) {
  nlohmann::json j = {{"parameters",
                       {{{"name", "iota_psi"}, {"lower", 0.1}, {"upper", 10}, {"scale", "log"}},
                        {{"name", "T_fraction"}, {"lower", 0.2}, {"upper", 0.95}}}},
                      {"objective", {{"minimize", nlohmann::json::parse(objective)}}},
                      {"method", {{"name", "random"}, {"batch", 8}}},
                      {"pareto", {{"algorithm", "random"}}},
                      {"budget", 20},
                      {"seed", 4}};
  return ParseTuningSpec(j, p);
}

TEST(BatchBackend, TuneSendsEveryBatchAndMatchesThreads) {
  const Problem p = PaperExampleProblem();
  const TuningSpec spec = RandomSpec(p, "\"messages\"");
  TuneOptions threaded;
  threaded.threads = 2;
  const TuneSummary a = Tune(p, spec, threaded);
  CountingBackend backend(true);
  TuneOptions o;
  o.threads = 1;
  o.backend = &backend;
  const TuneSummary b = Tune(p, spec, o);
  EXPECT_FALSE(b.served);
  EXPECT_EQ(backend.attached, 1);
  EXPECT_EQ(backend.evaluations, 20);
  EXPECT_GE(backend.batches, 3);  // batches of 8: 8, 8, 4 (the start may be its own)
  ExpectSameEvaluations(a.optimize.history, b.optimize.history);
  EXPECT_EQ(a.best_fitness, b.best_fitness);
}

TEST(BatchBackend, AWorkerIsServedAndRunsNothing) {
  const Problem p = PaperExampleProblem();
  CountingBackend tune_worker(false);
  TuneOptions o;
  o.backend = &tune_worker;
  o.journal_path = "/nonexistent/dir/run.sqlite";  // never opened by a worker
  o.on_start = [] { FAIL() << "a worker must not start the run"; };
  const TuneSummary s = Tune(p, RandomSpec(p, "\"messages\""), o);
  EXPECT_TRUE(s.served);
  EXPECT_EQ(tune_worker.attached, 1);
  EXPECT_EQ(tune_worker.evaluations, 0);
  EXPECT_TRUE(s.optimize.history.empty());

  CountingBackend pareto_worker(false);
  ParetoOptions po;
  po.backend = &pareto_worker;
  po.journal_path = "/nonexistent/dir/run.sqlite";
  const ParetoSummary ps = RunPareto(p, RandomSpec(p, R"(["messages", "convergence_time"])"), po);
  EXPECT_TRUE(ps.served);
  EXPECT_EQ(pareto_worker.attached, 1);
  EXPECT_EQ(pareto_worker.evaluations, 0);
}

TEST(BatchBackend, ParetoSendsEveryBatch) {
  const Problem p = PaperExampleProblem();
  const TuningSpec spec = RandomSpec(p, R"(["messages", "convergence_time"])");
  ParetoOptions threaded;
  threaded.threads = 2;
  const ParetoSummary a = RunPareto(p, spec, threaded);
  CountingBackend backend(true);
  ParetoOptions o;
  o.backend = &backend;
  const ParetoSummary b = RunPareto(p, spec, o);
  EXPECT_EQ(backend.evaluations, 20);
  ASSERT_EQ(a.front.size(), b.front.size());
  for (std::size_t i = 0; i < a.front.size(); ++i)
    EXPECT_EQ(a.front[i].objectives, b.front[i].objectives) << i;
}

// Asynchronous evaluation (pareto.evaluation "steady-state") streams its
// points through the backend's slots (Submit/Wait), answered newest first
// here, and still gives the threaded run's evaluations exactly.
TEST(BatchBackend, ParetoSteadyStateStreamsThroughTheSlots) {
  const Problem p = PaperExampleProblem();
  nlohmann::json j = {
      {"parameters",
       {{{"name", "iota_psi"},
         {"lower", 0.1},
         {"upper", 10},
         {"scale", "log"},
         {"per_follower", true}},
        {{"name", "T_fraction"}, {"lower", 0.2}, {"upper", 0.95}}}},
      {"objective", {{"minimize", {"messages", "convergence_time"}}}},
      {"pareto",
       {{"algorithm", "nsga2"}, {"population", 8}, {"evaluation", "steady-state"}, {"lag", 5}}},
      {"budget", 60},
      {"seed", 2}};
  const TuningSpec spec = ParseTuningSpec(j, p);
  ParetoOptions threaded;
  threaded.threads = 2;
  const ParetoSummary a = RunPareto(p, spec, threaded);
  CountingBackend backend(true);
  ParetoOptions o;
  o.threads = 1;
  o.backend = &backend;
  const ParetoSummary b = RunPareto(p, spec, o);
  EXPECT_EQ(backend.evaluations, 60);
  EXPECT_GT(backend.streamed, 30);  // the steady stages; the first populations are batches
  ExpectSameEvaluations(a.history, b.history);
}

}  // namespace
}  // namespace petune::tuning
