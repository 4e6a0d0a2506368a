// petune_bench: Google Benchmark of the simulator. Report medians:
//   petune_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace {

// One full 15 s simulation of the paper's example (default design), summary
// mode (no trajectories, no event times): what a tuner evaluates.
void BM_SimulatePaperExample(benchmark::State& state) {
  const petune::Simulator simulator(petune::PaperExampleProblem());
  auto context = simulator.CreateContext();
  const petune::RunOptions summary{false, false};
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, summary);
    benchmark::DoNotOptimize(r.messages);
  }
}
BENCHMARK(BM_SimulatePaperExample)->Unit(benchmark::kMillisecond);

// The same with PETM-C on (ῑ_ψ = ῑ_ω = 0.001, Table 5's second row).
void BM_SimulatePaperExamplePetmC(benchmark::State& state) {
  petune::Problem p = petune::PaperExampleProblem();
  p.design.petm_c = true;
  for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
  const petune::Simulator simulator(p);
  auto context = simulator.CreateContext();
  const petune::RunOptions summary{false, false};
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, summary);
    benchmark::DoNotOptimize(r.messages);
  }
}
BENCHMARK(BM_SimulatePaperExamplePetmC)->Unit(benchmark::kMillisecond);

// Full recording (trajectories + event times), as `petune simulate --out`.
void BM_SimulatePaperExampleRecorded(benchmark::State& state) {
  const petune::Simulator simulator(petune::PaperExampleProblem());
  auto context = simulator.CreateContext();
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, petune::RunOptions{});
    benchmark::DoNotOptimize(r.messages);
  }
}
BENCHMARK(BM_SimulatePaperExampleRecorded)->Unit(benchmark::kMillisecond);

// The Eigen::Dynamic fallback kernels (followers of unusual sizes).
void BM_SimulatePaperExampleDynamicKernels(benchmark::State& state) {
  const petune::Simulator simulator(petune::PaperExampleProblem(), true);
  auto context = simulator.CreateContext();
  const petune::RunOptions summary{false, false};
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, summary);
    benchmark::DoNotOptimize(r.messages);
  }
}
BENCHMARK(BM_SimulatePaperExampleDynamicKernels)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
