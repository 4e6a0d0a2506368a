// petune_bench: Google Benchmark of the simulator. Report medians:
//   petune_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace {

// Times repeated runs of one simulator with one reused context.
void RunSimulations(benchmark::State& state, const petune::Problem& problem,
                    const petune::RunOptions& options,
                    petune::KernelPath kernels = petune::KernelPath::kFastest) {
  const petune::Simulator simulator(problem, kernels);
  const petune::KernelInfo info = simulator.kernel_info();
  if (info.lane_groups > 0) state.SetLabel("lanes: " + info.lane_instruction_set);
  auto context = simulator.CreateContext();
  for (auto _ : state) {
    petune::SimulationResult r = simulator.Simulate(*context, options);
    benchmark::DoNotOptimize(r.messages);
  }
}

const petune::RunOptions kSummary{false, false};  // what a tuner evaluates

// One full 15 s simulation of the paper's example (default design), summary
// mode (no trajectories, no event times).
void BM_SimulatePaperExample(benchmark::State& state) {
  RunSimulations(state, petune::PaperExampleProblem(), kSummary);
}
BENCHMARK(BM_SimulatePaperExample)->Unit(benchmark::kMillisecond);

// The same with PETM-C on (ῑ_ψ = ῑ_ω = 0.001, Table 5's second row).
void BM_SimulatePaperExamplePetmC(benchmark::State& state) {
  petune::Problem p = petune::PaperExampleProblem();
  p.design.petm_c = true;
  for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
  RunSimulations(state, p, kSummary);
}
BENCHMARK(BM_SimulatePaperExamplePetmC)->Unit(benchmark::kMillisecond);

// Full recording (trajectories + event times), as `petune simulate --out`.
void BM_SimulatePaperExampleRecorded(benchmark::State& state) {
  RunSimulations(state, petune::PaperExampleProblem(), petune::RunOptions{});
}
BENCHMARK(BM_SimulatePaperExampleRecorded)->Unit(benchmark::kMillisecond);

// The same without lane groups (a fixed-size kernel per follower, as before
// the lane kernels), and with the lane kernels' generic code.
void BM_SimulatePaperExamplePerFollower(benchmark::State& state) {
  RunSimulations(state, petune::PaperExampleProblem(), kSummary, petune::KernelPath::kPerFollower);
}
BENCHMARK(BM_SimulatePaperExamplePerFollower)->Unit(benchmark::kMillisecond);
void BM_SimulatePaperExampleGenericLanes(benchmark::State& state) {
  RunSimulations(state, petune::PaperExampleProblem(), kSummary, petune::KernelPath::kGenericLanes);
}
BENCHMARK(BM_SimulatePaperExampleGenericLanes)->Unit(benchmark::kMillisecond);

// The Eigen::Dynamic fallback kernels (followers of sizes without a fast path).
void BM_SimulatePaperExampleDynamicKernels(benchmark::State& state) {
  RunSimulations(state, petune::PaperExampleProblem(), kSummary, petune::KernelPath::kDynamic);
}
BENCHMARK(BM_SimulatePaperExampleDynamicKernels)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
