// Pareto archive (non-domination, hypervolume, knee) against hand-computed
// fronts; small multi-objective runs on the paper's example: identical
// fronts with 1 and N threads, resume, export round trip, C header.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "petune/codegen/c_export.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/space.hpp"

namespace petune::tuning {
namespace {

using codegen::DesignCHeader;
using io::PickFrontPoint;
using io::PointProblemJson;
using io::PointProvenance;

using nlohmann::json;

TEST(ParetoArchive, KeepsOnlyNonDominatedPoints) {
  ParetoArchive a(2);
  EXPECT_TRUE(a.Add(0, {3, 3}));
  EXPECT_TRUE(a.Add(1, {1, 4}));
  EXPECT_TRUE(a.Add(2, {4, 1}));
  EXPECT_FALSE(a.Add(3, {3, 3}));  // equal: the earlier id stays
  EXPECT_FALSE(a.Add(4, {5, 5}));  // dominated
  EXPECT_TRUE(a.Add(5, {2, 2}));   // dominates {3, 3}
  const std::vector<ParetoPoint> f = a.Front();
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].id, 1);
  EXPECT_EQ(f[1].id, 5);
  EXPECT_EQ(f[2].id, 2);
  for (const ParetoPoint& p : f)
    for (const ParetoPoint& q : f) EXPECT_FALSE(Dominates(p.objectives, q.objectives));
  EXPECT_TRUE(Dominates({1, 2}, {1, 3}));
  EXPECT_FALSE(Dominates({1, 3}, {1, 3}));
}

TEST(ParetoArchive, HypervolumeMatchesHandComputation) {
  // Front {1,4}, {2,2}, {4,1}, reference (5,5):
  // staircase areas 1*1 (x 1..2, y 4..5) + 2*3 (x 2..4, y 2..5) + 1*4 (x 4..5, y 1..5) = 11.
  ParetoArchive a(2);
  a.Add(0, {1, 4});
  a.Add(1, {2, 2});
  a.Add(2, {4, 1});
  EXPECT_NEAR(a.Hypervolume({5, 5}), 11.0, 1e-12);
  // Points outside the reference box do not count: reference (3, 5) sees {1,4}, {2,2}.
  EXPECT_NEAR(a.Hypervolume({3, 5}), 1.0 * 1 + 1.0 * 3, 1e-12);
  EXPECT_EQ(a.Hypervolume({0.5, 0.5}), 0.0);
  // 3 objectives: one point (1,1,1) and reference (2,3,4): 1*2*3 = 6.
  ParetoArchive b(3);
  b.Add(0, {1, 1, 1});
  EXPECT_NEAR(b.Hypervolume({2, 3, 4}), 6.0, 1e-12);
  b.Add(1, {0.5, 2, 1});  // adds 0.5*1*3 = 1.5
  EXPECT_NEAR(b.Hypervolume({2, 3, 4}), 7.5, 1e-12);
}

TEST(ParetoArchive, KneeIsClosestToTheIdealPoint) {
  // Scaled to [0,1]: {0,1}, {0.1,0.2}, {1,0}: the middle one is the knee.
  ParetoArchive a(2);
  a.Add(7, {0, 10});
  a.Add(8, {1, 2});
  a.Add(9, {10, 0});
  const std::int64_t k = a.Knee();
  ASSERT_GE(k, 0);
  EXPECT_EQ(a.Front()[static_cast<std::size_t>(k)].id, 8);
  EXPECT_EQ(ParetoArchive(2).Knee(), -1);
  // Only the points inside the reference box compete: with reference (5, 11)
  // {0,10} and {1,2} remain; scaled they are (0,1) and (1,0), a tie that goes
  // to the earlier front position, {0,10}. Adding {2,1} inside: scaled
  // {0,10} (0,1), {1,2} (0.5,1/9), {2,1} (1,0): {1,2} is the knee again.
  EXPECT_EQ(a.Front()[static_cast<std::size_t>(a.Knee({5, 11}))].id, 7);
  a.Add(10, {2, 1});
  EXPECT_EQ(a.Front()[static_cast<std::size_t>(a.Knee({5, 11}))].id, 8);
  // No point inside: the whole front.
  EXPECT_EQ(a.Front()[static_cast<std::size_t>(a.Knee({-1, -1}))].id,
            a.Front()[static_cast<std::size_t>(a.Knee())].id);
}

TuningSpec SmallSpec(int budget) {
  json j = json::parse(R"({
    "parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log"},
      {"name": "K_poles", "lower": -8, "upper": -0.5},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9}
    ],
    "objective": {"minimize": ["messages", "convergence_time"]},
    "pareto": {"algorithm": "nsga2", "population": 8},
    "seed": 5
  })");
  j["budget"] = budget;
  return ParseTuningSpec(j, PaperExampleProblem());
}

std::vector<std::pair<std::int64_t, Vector>> Ids(const ParetoSummary& s) {
  std::vector<std::pair<std::int64_t, Vector>> out;
  for (const ParetoPoint& p : s.front) out.emplace_back(p.id, p.objectives);
  return out;
}

// Every front point is non-dominated by any feasible evaluation of the run.
void ExpectNonDominatedFront(const ParetoSummary& s) {
  for (const ParetoPoint& p : s.front)
    for (const EvaluationRecord& r : s.history)
      if (Feasible(r.detail, 2, 1e-12)) {
        EXPECT_FALSE(Dominates(Vector(r.detail.fitness.begin(), r.detail.fitness.begin() + 2),
                               p.objectives));
      }
}

TEST(ParetoRun, IdenticalFrontsWithOneAndTwoThreads) {
  const TuningSpec spec = SmallSpec(40);
  ParetoOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const ParetoSummary a = RunPareto(PaperExampleProblem(), spec, o1);
  const ParetoSummary b = RunPareto(PaperExampleProblem(), spec, o2);
  EXPECT_EQ(a.status, ParetoStatus::kFront);
  EXPECT_FALSE(a.front.empty());
  EXPECT_EQ(Ids(a), Ids(b));
  ASSERT_EQ(a.hypervolume.size(), b.hypervolume.size());
  for (std::size_t k = 0; k < a.hypervolume.size(); ++k)
    EXPECT_EQ(a.hypervolume[k].hypervolume, b.hypervolume[k].hypervolume);
  // Hypervolume never decreases (archive over all evaluations).
  for (std::size_t k = 1; k < a.hypervolume.size(); ++k)
    EXPECT_GE(a.hypervolume[k].hypervolume, a.hypervolume[k - 1].hypervolume);
  ExpectNonDominatedFront(a);
}

TEST(ParetoRun, OtherAlgorithmsRun) {
  for (const char* algorithm : {"moead", "nspso", "epsilon", "random"}) {
    TuningSpec spec = SmallSpec(32);
    spec.pareto["algorithm"] = algorithm;
    ParetoOptions o;
    o.threads = 2;
    const ParetoSummary s = RunPareto(PaperExampleProblem(), spec, o);
    EXPECT_EQ(s.status, ParetoStatus::kFront) << algorithm;
    EXPECT_LE(s.evaluations, 32) << algorithm;
  }
}

// The island and initial-sample variants of the tied stage: deterministic
// for any thread count, within the budget, and the archive's front is
// non-dominated by every feasible evaluation.
TEST(ParetoRun, IslandsAndInitialSamplesAreDeterministic) {
  TuningSpec spec = SmallSpec(96);
  spec.pareto["islands"] = 3;
  spec.pareto["migration_interval"] = 1;
  spec.pareto["initial_samples"] = 2;
  spec.pareto["tied_fraction"] = 0.6;
  ParetoOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const ParetoSummary a = RunPareto(PaperExampleProblem(), spec, o1);
  const ParetoSummary b = RunPareto(PaperExampleProblem(), spec, o2);
  EXPECT_EQ(a.status, ParetoStatus::kFront);
  EXPECT_EQ(Ids(a), Ids(b));
  EXPECT_LE(a.evaluations, 96);
  EXPECT_GT(a.evaluations, 8 * 3 * 2);  // past the islands' first populations
  ExpectNonDominatedFront(a);
}

// The refinement stage: it starts once the search has used its share, takes
// the rest of the budget, evaluates through the log (the same front on 1 and
// 2 threads) and its points enter the archive (one of them on the front
// here: ε-constraint solves from front points improve it).
TEST(ParetoRun, RefinementStageTakesTheRestOfTheBudget) {
  TuningSpec spec = SmallSpec(160);
  spec.pareto["refine_fraction"] = 0.5;
  spec.pareto["refine_points"] = 4;
  ParetoOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const ParetoSummary a = RunPareto(PaperExampleProblem(), spec, o1);
  const ParetoSummary b = RunPareto(PaperExampleProblem(), spec, o2);
  EXPECT_EQ(a.status, ParetoStatus::kFront);
  EXPECT_EQ(Ids(a), Ids(b));
  ASSERT_GE(a.refine_started, 0);
  EXPECT_LE(a.refine_started, 80);
  EXPECT_GT(a.refine_started, 40);
  EXPECT_GT(a.evaluations, a.refine_started + 40);
  EXPECT_LE(a.evaluations, 160);
  ExpectNonDominatedFront(a);
  EXPECT_TRUE(std::any_of(a.front.begin(), a.front.end(),
                          [&](const ParetoPoint& p) { return p.id >= a.refine_started; }));
  // The stages, in order, cover every evaluation once.
  ASSERT_EQ(a.stages.size(), 3u);
  EXPECT_EQ(a.stages[0].name, "tied");
  EXPECT_EQ(a.stages[1].name, "search");
  EXPECT_EQ(a.stages[2].name, "refine");
  EXPECT_EQ(a.stages[0].first, 0);
  for (std::size_t k = 1; k < a.stages.size(); ++k)
    EXPECT_EQ(a.stages[k].first, a.stages[k - 1].end);
  EXPECT_EQ(a.stages[2].first, a.refine_started);
  EXPECT_EQ(a.stages[2].end, a.evaluations);
  // Without it, the search itself takes the whole budget.
  const ParetoSummary plain = RunPareto(PaperExampleProblem(), SmallSpec(160), o2);
  EXPECT_EQ(plain.refine_started, -1);
  ASSERT_EQ(plain.stages.size(), 2u);
  EXPECT_EQ(plain.stages[1].end, plain.evaluations);
}

TEST(ParetoRun, ResumeEqualsUninterruptedRun) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_pareto_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string journal = (dir / "run.sqlite").string();
  const TuningSpec spec = SmallSpec(40);
  ParetoOptions full;
  full.threads = 2;
  const ParetoSummary reference = RunPareto(PaperExampleProblem(), spec, full);

  ParetoOptions first;
  first.threads = 2;
  first.journal_path = journal;
  int batches = 0;
  first.stop = [&] { return ++batches > 3; };
  const ParetoSummary stopped = RunPareto(PaperExampleProblem(), spec, first);
  EXPECT_EQ(stopped.status, ParetoStatus::kStopped);
  EXPECT_LT(stopped.evaluations, 40);

  ParetoOptions again;
  again.threads = 1;
  again.journal_path = journal;
  again.resume = true;
  const ParetoSummary resumed = RunPareto(PaperExampleProblem(), spec, again);
  EXPECT_EQ(resumed.replayed, stopped.evaluations);
  EXPECT_EQ(Ids(resumed), Ids(reference));
  std::filesystem::remove_all(dir);
}

TEST(ParetoRun, EpsilonSweepEvaluatesThroughTheLogAndResumes) {
  TuningSpec spec = SmallSpec(30);
  spec.pareto = json{{"algorithm", "epsilon"}, {"epsilon_steps", 3}};
  ParetoOptions full;
  full.threads = 2;
  const ParetoSummary reference = RunPareto(PaperExampleProblem(), spec, full);
  EXPECT_EQ(reference.status, ParetoStatus::kFront);
  EXPECT_EQ(reference.evaluations, static_cast<std::int64_t>(reference.history.size()));
  EXPECT_GT(reference.evaluations, 20);  // the sub-runs' budgets add up to the run's
  // Every sub-run starts from the starting design; it is simulated once.
  const Vector& x0 = reference.history.front().x;
  EXPECT_EQ(std::count_if(reference.history.begin(), reference.history.end(),
                          [&](const EvaluationRecord& r) { return r.x == x0; }),
            1);

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_eps_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ParetoOptions first;
  first.threads = 1;
  first.journal_path = (dir / "run.sqlite").string();
  int polls = 0;
  first.stop = [&] { return ++polls > 12; };
  const ParetoSummary stopped = RunPareto(PaperExampleProblem(), spec, first);
  EXPECT_EQ(stopped.status, ParetoStatus::kStopped);
  EXPECT_LT(stopped.evaluations, reference.evaluations);
  ParetoOptions again = full;
  again.journal_path = first.journal_path;
  again.resume = true;
  const ParetoSummary resumed = RunPareto(PaperExampleProblem(), spec, again);
  EXPECT_EQ(resumed.replayed, stopped.evaluations);
  EXPECT_EQ(resumed.evaluations, reference.evaluations);
  EXPECT_EQ(Ids(resumed), Ids(reference));
  std::filesystem::remove_all(dir);
}

TEST(ParetoRun, InitialDesignsJoinTheFirstPopulation) {
  const Problem base = PaperExampleProblem();
  const TuningSpec spec = SmallSpec(16);
  // A design of the space that is much cheaper in messages than the paper's:
  // large PETM-B thresholds, slow decay.
  const ParameterSpace space(base, spec.parameters);
  Vector x = space.Initial();
  for (std::size_t k = 0; k < x.size(); ++k)
    if (space.names()[k].rfind("iota_psi", 0) == 0) x[k] = space.upper()[k];
  const Problem good = space.Decode(x);
  ParetoOptions o;
  o.threads = 2;
  o.initial_designs.push_back({"good.json", good});
  const ParetoSummary s = RunPareto(base, spec, o);
  ASSERT_EQ(s.initial_points.size(), 1u);
  EXPECT_EQ(s.initial_points[0].first, "good.json");
  const EvaluationRecord& r = s.history[static_cast<std::size_t>(s.initial_points[0].second)];
  EXPECT_EQ(r.index, 1);  // right after the starting design
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(r.x[k], x[k], 1e-9);
  EXPECT_TRUE(s.notes.empty());
  // Its messages are those of simulating it directly.
  const objectives::Evaluation direct = objectives::EvaluateResult(
      good, Simulator(good).Simulate(RunOptions{false, false}), spec.metrics);
  EXPECT_EQ(r.detail.fitness[0], direct.metrics.at("messages"));
  // front.json lists it.
  const json front = FrontJson(s, spec);
  ASSERT_EQ(front["initial_designs"].size(), 1u);
  EXPECT_EQ(front["initial_designs"][0]["id"], 1);

  // A design of another system is refused; one outside the box gets a note.
  Problem other = base;
  other.system.followers[0].A(0, 0) += 1.0;
  ParetoOptions bad = o;
  bad.initial_designs = {{"other.json", other}};
  EXPECT_THROW(RunPareto(base, spec, bad), InputError);
  Problem outside = good;
  for (FollowerDesign& f : outside.design.followers) f.iota_psi = 1e3;
  ParetoOptions clamped = o;
  clamped.initial_designs = {{"outside.json", outside}};
  EXPECT_EQ(RunPareto(base, spec, clamped).notes.size(), 1u);
}

TEST(ParetoRun, ThreeObjectivesWithPetmC) {
  Problem base = PaperExampleProblem();
  base.design.petm_c = true;
  for (FollowerDesign& f : base.design.followers) f.iota_omega_bar = 0.001;
  json j = json::parse(R"({
    "parameters": [
      {"name": "iota_psi_bar", "lower": 1e-4, "upper": 0.05, "scale": "log"},
      {"name": "iota_omega_bar", "lower": 1e-4, "upper": 0.05, "scale": "log"},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9}
    ],
    "objective": {"minimize": ["messages", "convergence_time", "final_error"]},
    "pareto": {"algorithm": "nsga2", "population": 8},
    "budget": 24, "seed": 2
  })");
  const TuningSpec spec = ParseTuningSpec(j, base);
  ParetoOptions o;
  o.threads = 2;
  const ParetoSummary s = RunPareto(base, spec, o);
  ASSERT_EQ(s.status, ParetoStatus::kFront);
  ASSERT_EQ(s.reference.size(), 3u);
  for (const ParetoPoint& p : s.front) {
    ASSERT_EQ(p.objectives.size(), 3u);
    for (const ParetoPoint& q : s.front) EXPECT_FALSE(Dominates(p.objectives, q.objectives));
    // The third objective is the simulated final error of that design.
    const EvaluationRecord& r = s.history[static_cast<std::size_t>(p.id)];
    EXPECT_EQ(p.objectives[2], r.detail.evaluation.metrics.at("final_error"));
  }
  // Each point's three objectives are those of simulating its exported design.
  const json front = json::parse(FrontJson(s, spec).dump());
  for (const json& point : front["points"]) {
    const Problem p = io::ParseProblem(PointProblemJson(front, point));
    const objectives::Evaluation e = objectives::EvaluateResult(
        p, Simulator(p).Simulate(RunOptions{false, false}), spec.metrics);
    for (const char* m : {"messages", "convergence_time", "final_error"})
      EXPECT_EQ(e.metrics.at(m), point["objectives"][m].get<double>()) << m;
  }
  EXPECT_EQ(FrontJson(s, spec)["objectives"].size(), 3u);
}

TEST(ParetoExport, JsonRoundTripReproducesMetricsAndHeaderCompiles) {
  const TuningSpec spec = SmallSpec(24);
  ParetoOptions o;
  o.threads = 2;
  const ParetoSummary s = RunPareto(PaperExampleProblem(), spec, o);
  ASSERT_FALSE(s.front.empty());
  const json front = json::parse(FrontJson(s, spec).dump());  // through text, as on disk
  for (const char* pick : {"knee", "best:messages", "best:convergence_time"}) {
    const json& point = PickFrontPoint(front, pick);
    const Problem problem = io::ParseProblem(json::parse(PointProblemJson(front, point).dump()));
    const objectives::Evaluation e = objectives::EvaluateResult(
        problem, Simulator(problem).Simulate(RunOptions{false, false}), spec.metrics);
    EXPECT_EQ(e.metrics.at("messages"), point["metrics"]["messages"].get<double>()) << pick;
    EXPECT_EQ(e.metrics.at("convergence_time"), point["metrics"]["convergence_time"].get<double>())
        << pick;
  }
  EXPECT_THROW(PickFrontPoint(front, "nonsense"), InputError);
  EXPECT_THROW(PickFrontPoint(front, "123456"), InputError);
  const json& knee = PickFrontPoint(front, "knee");
  const std::string header = DesignCHeader(io::ParseProblem(PointProblemJson(front, knee)),
                                           PointProvenance(front, knee, "test"));
  const std::filesystem::path h = std::filesystem::temp_directory_path() /
                                  ("petune_design_" + std::to_string(::getpid()) + ".h");
  std::ofstream(h) << header;
  const std::string cmd = "cc -std=c99 -pedantic -fsyntax-only -x c " + h.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << header;
  std::filesystem::remove(h);
  EXPECT_EQ(SpecHash(json::parse(R"({"b":1,"a":2})")), SpecHash(json::parse(R"({"a":2,"b":1})")));
}

// A reference point scopes the search; pruning (stopping out-of-scope
// simulations early) must change neither the search nor the front.
TEST(ParetoRun, PruningChangesNeitherTheSearchNorTheFront) {
  // The ε-sweep stays near the start: a tighter box makes it leave it.
  for (const auto& [algorithm, box] :
       {std::pair<const char*, Vector>{"nsga2", {250, 6}}, {"epsilon", {175, 4.7}}}) {
    SCOPED_TRACE(algorithm);
    TuningSpec spec = SmallSpec(96);
    spec.pareto["algorithm"] = algorithm;
    spec.pareto["reference"] = box;
    ParetoOptions pruned, unpruned;
    pruned.threads = 2;
    unpruned.threads = 2;
    unpruned.prune = false;
    const ParetoSummary a = RunPareto(PaperExampleProblem(), spec, pruned);
    const ParetoSummary b = RunPareto(PaperExampleProblem(), spec, unpruned);
    ASSERT_EQ(a.status, ParetoStatus::kFront);
    EXPECT_EQ(Ids(a), Ids(b));
    ASSERT_EQ(a.history.size(), b.history.size());
    for (std::size_t k = 0; k < a.history.size(); ++k) EXPECT_EQ(a.history[k].x, b.history[k].x);
    EXPECT_EQ(a.hypervolume.back().hypervolume, b.hypervolume.back().hypervolume);
    EXPECT_GT(a.out_of_scope, 0);
    EXPECT_EQ(a.out_of_scope, b.out_of_scope);
    EXPECT_GT(a.pruned, 0);
    EXPECT_EQ(b.pruned, 0);
    EXPECT_GT(a.pruned_simulated_time_saved, 0.0);
    for (const ParetoPoint& p : a.front) {
      EXPECT_LE(p.objectives[0], box[0]);
      EXPECT_LE(p.objectives[1], box[1]);
    }
    // Every evaluation the unpruned run simulated fully is out of scope exactly
    // when its full metrics are outside the box (an undefined convergence
    // time, not converged, is outside).
    for (const EvaluationRecord& r : b.history) {
      const auto& e = r.detail.evaluation;
      if (e.status != objectives::EvaluationStatus::kOk &&
          e.status != objectives::EvaluationStatus::kOutOfScope)
        continue;
      const bool outside =
          e.metrics.at("messages") > box[0] || !(e.metrics.at("convergence_time") <= box[1]);
      EXPECT_EQ(outside, e.status == objectives::EvaluationStatus::kOutOfScope) << r.index;
    }
    // The default rule's hypervolume is reported beside the given reference's.
    EXPECT_EQ(a.default_reference.size(), 2u);
    EXPECT_EQ(a.reference, box);
  }
}

// A run started (journal `name` in `dir`) with `spec`'s budget on `threads`
// threads, then resumed with --budget `more`: the finished run and its
// extension.
std::pair<ParetoSummary, ParetoSummary> RunThenExtend(const TuningSpec& spec, int threads,
                                                      const std::filesystem::path& dir,
                                                      const std::string& name, std::int64_t more) {
  ParetoOptions first;
  first.threads = threads;
  first.journal_path = (dir / name).string();
  ParetoSummary short_run = RunPareto(PaperExampleProblem(), spec, first);
  ParetoOptions again = first;
  again.resume = true;
  again.budget = more;
  return {std::move(short_run), RunPareto(PaperExampleProblem(), spec, again)};
}

// --resume with a larger budget continues a finished run: it replays it (its
// stages keep the plan it was started with, kept in the journal) and goes on
// past it, the same on any thread count. A fresh run of that budget plans
// its stages for it instead (--budget scales them).
TEST(ParetoRun, ResumeWithALargerBudgetExtendsTheRun) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_extend_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const TuningSpec spec = SmallSpec(48);
  const auto [short_run, extended] = RunThenExtend(spec, 2, dir, "two.sqlite", 96);
  ASSERT_EQ(short_run.evaluations, 48);
  EXPECT_EQ(extended.replayed, 48);
  EXPECT_EQ(extended.evaluations, 96);
  for (std::size_t k = 0; k < 48; ++k)
    EXPECT_EQ(extended.history[k].x, short_run.history[k].x) << k;
  ASSERT_FALSE(extended.stages.empty());
  EXPECT_EQ(extended.stages.front().name, "tied");
  EXPECT_EQ(extended.stages.front().end, short_run.stages.front().end);
  const auto [short_one, extended_one] = RunThenExtend(spec, 1, dir, "one.sqlite", 96);
  EXPECT_EQ(Ids(extended_one), Ids(extended));
  EXPECT_EQ(extended_one.hypervolume.back().hypervolume, extended.hypervolume.back().hypervolume);
  // Fresh with --budget 96: its tied stage is planned for 96, twice as long.
  ParetoOptions whole;
  whole.threads = 2;
  whole.budget = 96;
  const ParetoSummary fresh = RunPareto(PaperExampleProblem(), spec, whole);
  ASSERT_FALSE(fresh.stages.empty());
  EXPECT_EQ(fresh.stages.front().name, "tied");
  EXPECT_GT(fresh.stages.front().end, short_run.stages.front().end + 8);
  std::filesystem::remove_all(dir);
}

// With the refinement stage too: the extension replays the first run,
// whose refinement starts where it did, and refines further.
TEST(ParetoRun, ResumeWithALargerBudgetExtendsTheRefinement) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_refine_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  TuningSpec spec = SmallSpec(120);
  spec.pareto["refine_fraction"] = 0.4;
  spec.pareto["refine_points"] = 3;
  spec.pareto["refine_rounds"] = 2;
  const auto [short_run, extended] = RunThenExtend(spec, 2, dir, "two.sqlite", 200);
  ASSERT_GE(short_run.refine_started, 0);
  EXPECT_EQ(extended.replayed, short_run.evaluations);
  EXPECT_GT(extended.evaluations, short_run.evaluations);
  EXPECT_EQ(extended.refine_started, short_run.refine_started);
  const auto [short_one, extended_one] = RunThenExtend(spec, 1, dir, "one.sqlite", 200);
  EXPECT_EQ(Ids(extended_one), Ids(extended));
  std::filesystem::remove_all(dir);
}

TEST(ParetoSpec, RejectsBadSettings) {
  EXPECT_THROW(ParseParetoSettings(json{{"algorithm", "nope"}}, 2), InputError);
  // No silent 32-bit wrap-around (4294967336 = 2^32 + 40).
  EXPECT_THROW(ParseParetoSettings(json{{"population", 4294967336ull}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"tied_fraction", 1.0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"scope_factor", 0.5}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"prune", 1}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"epsilon_method", "bogus"}}, 2), InputError);
  // The refinement stage's settings: each bound, and the sweep that has no
  // stage to leave for it.
  EXPECT_THROW(ParseParetoSettings(json{{"refine_method", "bogus"}}, 2), InputError);
  EXPECT_EQ(ParseParetoSettings(json{{"refine_method", "sbplx"}}, 2).refine_method, "sbplx");
  EXPECT_THROW(ParseParetoSettings(json{{"refine_fraction", 1.0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"refine_fraction", 0.6}}, 2), InputError);  // + 0.4 tied
  EXPECT_EQ(ParseParetoSettings(json{{"refine_fraction", 0.5}}, 2).refine_fraction, 0.5);
  EXPECT_THROW(ParseParetoSettings(json{{"refine_points", 0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"refine_rounds", 0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"refine_step", 0.0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"algorithm", "epsilon"}, {"refine_fraction", 0.2}}, 2),
               InputError);
  // The target stage: one limit per objective (null: none), a limit on one
  // besides the first, and its share within what the other stages leave.
  const ParetoSettings t = ParseParetoSettings(
      json{{"target_fraction", 0.2}, {"target", {nullptr, 4.5}}, {"target_points", 3}}, 2);
  EXPECT_TRUE(std::isnan(t.target[0]));
  EXPECT_EQ(t.target[1], 4.5);
  EXPECT_EQ(t.target_points, 3);
  EXPECT_THROW(ParseParetoSettings(json{{"target_fraction", 0.2}, {"target", {4.5, nullptr}}}, 2),
               InputError);  // only the minimised objective limited
  EXPECT_THROW(ParseParetoSettings(json{{"target_fraction", 0.2}}, 2), InputError);  // no target
  EXPECT_THROW(ParseParetoSettings(json{{"target", {nullptr, 4.5, 1.0}}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"target", {nullptr, "4.5"}}}, 2), InputError);
  EXPECT_THROW(
      ParseParetoSettings(
          json{{"target_fraction", 0.3}, {"refine_fraction", 0.3}, {"target", {nullptr, 4.5}}}, 2),
      InputError);  // + 0.4 tied: nothing left for the search
  EXPECT_THROW(ParseParetoSettings(json{{"target_rounds", 0}}, 2), InputError);
  EXPECT_EQ(ParseParetoSettings(json{{"tied_fraction", 0}}, 2).tied_fraction, 0.0);
  EXPECT_THROW(ParseParetoSettings(json{{"population", 10}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"reference", {1.0}}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"bogus", 1}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"islands", 0}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"migration_interval", -1}}, 2), InputError);
  EXPECT_THROW(ParseParetoSettings(json{{"initial_samples", 0}}, 2), InputError);
  EXPECT_EQ(ParseParetoSettings(json(), 2).algorithm, "nsga2");
}

// Every algorithm of the table maps to its own enum and back, and the
// settings accept exactly the table's names.
TEST(ParetoAlgorithms, EveryNameRoundTrips) {
  std::set<ParetoAlgorithm> seen;
  for (const std::string& name : ParetoAlgorithmNames()) {
    ParetoAlgorithm a{};
    ASSERT_TRUE(StringToParetoAlgorithm(name, &a)) << name;
    EXPECT_EQ(ParetoAlgorithmToString(a), name);
    EXPECT_TRUE(seen.insert(a).second) << "two names for one algorithm: " << name;
    ParetoSettings s;
    s.algorithm = name;
    std::string error;
    EXPECT_TRUE(s.IsValid(&error)) << name << ": " << error;
  }
  ParetoAlgorithm a = ParetoAlgorithm::kRandom;
  EXPECT_FALSE(StringToParetoAlgorithm("nsga3", &a));
  EXPECT_EQ(a, ParetoAlgorithm::kRandom);
}

}  // namespace
}  // namespace petune::tuning
