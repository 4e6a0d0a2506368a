// Generated networks (petune::generate): one full simulation and one
// certification of a random tree (in-degree ≤ 2, N/16 cross edges) of the
// paper's second-order followers, N = 4 … 1024, and the large networks of
// issue 32 (N = 1024 … 100 000: T_max on the structured path, Certify,
// one simulation). Report medians:
//   petune_bench --benchmark_filter=Network --benchmark_repetitions=5
//                --benchmark_report_aggregates_only=true
// The smoke run of scripts/test.sh bounds N to 64 (PETUNE_BENCH_MAX_N).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "petune/core/simulator.hpp"
#include "petune/generate/network.hpp"
#include "petune/theory/theory.hpp"

namespace {

// The networks: tree, second-order, seed 1, 15 s horizon.
petune::Problem Network(int N, double T) {
  petune::generate::NetworkOptions o;
  o.family = petune::generate::Family::kTree;
  o.followers = N;
  o.T = T;
  return petune::generate::GenerateProblem(o);
}

// One 15 s simulation at T = 𝒯 = 0.002 s (7500 instants), summary mode.
void BM_SimulateNetwork(benchmark::State& state) {
  const petune::Simulator simulator(Network(static_cast<int>(state.range(0)), 0.002));
  auto context = simulator.CreateContext();
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, petune::RunOptions{false, false});
    benchmark::DoNotOptimize(r.messages);
  }
  state.counters["followers"] = static_cast<double>(state.range(0));
}

// theory::Certify (assumptions, T_max, every 𝒯_max,i, φ_i8), as `petune check`.
void BM_CheckNetwork(benchmark::State& state) {
  const petune::Problem problem = Network(static_cast<int>(state.range(0)), 0.005);
  for (auto _ : state) {
    const petune::theory::CertificationReport r = petune::theory::Certify(problem);
    benchmark::DoNotOptimize(r.certified);
  }
}

// T_max (eq:10-1) alone on each path of GraphAlgebraOptions: where the
// structured path overtakes the dense one (dense_max_followers).
void TMaxOnPath(benchmark::State& state, petune::theory::AlgebraPath path) {
  const petune::Problem problem = Network(static_cast<int>(state.range(0)), 0.005);
  petune::theory::GraphAlgebraOptions options;
  options.path = path;
  for (auto _ : state) {
    benchmark::DoNotOptimize(petune::theory::ComputeTMax(problem.system, 3.0, options).T_max);
  }
}
void BM_TMaxDense(benchmark::State& state) {
  TMaxOnPath(state, petune::theory::AlgebraPath::kDense);
}
void BM_TMaxStructured(benchmark::State& state) {
  TMaxOnPath(state, petune::theory::AlgebraPath::kStructured);
}
BENCHMARK(BM_TMaxDense)->RangeMultiplier(2)->Range(8, 128)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TMaxStructured)->RangeMultiplier(2)->Range(8, 128)->Unit(benchmark::kMicrosecond);

// N = 4, 16, 64, 256, 1024, up to PETUNE_BENCH_MAX_N when set.
void Sizes(benchmark::internal::Benchmark* b) {
  const char* limit = std::getenv("PETUNE_BENCH_MAX_N");
  const long max_n = limit != nullptr ? std::atol(limit) : 1024;
  for (long n = 4; n <= 1024 && n <= max_n; n *= 4) b->Arg(n);
}

BENCHMARK(BM_SimulateNetwork)->Apply(Sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckNetwork)->Apply(Sizes)->Unit(benchmark::kMillisecond);

// The large networks, N = 1024, 4096, 10 000, 100 000 (up to
// PETUNE_BENCH_MAX_N). Generating the 100 000-follower problem takes ≈ 20 s
// (pole placement per follower), outside the timing; one iteration each.
void LargeSizes(benchmark::internal::Benchmark* b) {
  const char* limit = std::getenv("PETUNE_BENCH_MAX_N");
  const long max_n = limit != nullptr ? std::atol(limit) : 100000;
  bool any = false;
  for (long n : {1024L, 4096L, 10000L, 100000L}) {
    if (n > max_n) continue;
    b->Arg(n);
    any = true;
  }
  if (!any) b->Arg(max_n);  // the smoke run's size
  b->Iterations(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
}

// T_max (eq:10-1) with its error bound: the sparse P, its residual, three Lanczos norms.
void BM_TMaxLarge(benchmark::State& state) {
  const petune::Problem problem = Network(static_cast<int>(state.range(0)), 0.002);
  petune::theory::TMaxDetails d;
  for (auto _ : state) {
    d = petune::theory::ComputeTMax(problem.system, 3.0);
    benchmark::DoNotOptimize(d.T_max);
  }
  state.counters["P_nonzeros"] = static_cast<double>(d.P_nonzeros);
  state.counters["margin"] = d.RelativeMargin();
}
// theory::Certify, as `petune check`.
void BM_CheckLarge(benchmark::State& state) {
  const petune::Problem problem = Network(static_cast<int>(state.range(0)), 0.002);
  for (auto _ : state) {
    const petune::theory::CertificationReport r = petune::theory::Certify(problem);
    benchmark::DoNotOptimize(r.certified);
  }
}
// One 15 s simulation at T = 𝒯 = 0.002 s, summary mode (BM_SimulateNetwork's).
void BM_SimulateLarge(benchmark::State& state) { BM_SimulateNetwork(state); }
BENCHMARK(BM_TMaxLarge)->Apply(LargeSizes);
BENCHMARK(BM_CheckLarge)->Apply(LargeSizes);
BENCHMARK(BM_SimulateLarge)->Apply(LargeSizes);

}  // namespace
