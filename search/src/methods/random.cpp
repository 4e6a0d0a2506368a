// tune's uniform random search in batches (the batches run on the pool).
#include <random>

#include "registry.hpp"
#include "petune/search/internal/sampling.hpp"

namespace petune::tuning::internal {
namespace {

std::string RunRandom(EvaluationLog& log, const MethodSpec& m, const Vector& x0,
                      std::uint64_t seed) {
  const auto [lb, ub] = log.problem().get_bounds();
  std::mt19937_64 engine(seed);
  const std::size_t batch = m.batch > 0 ? static_cast<std::size_t>(m.batch) : 32;
  bool first = m.start_at_initial;
  while (!log.Exhausted()) {
    std::vector<Vector> xs;
    for (std::size_t b = 0; b < batch; ++b) {
      if (first) {
        xs.push_back(x0);
        first = false;
        continue;
      }
      xs.push_back(Uniform(engine, lb, ub));
    }
    if (log.Evaluate(xs).size() < xs.size()) break;
  }
  return "sampled";
}

}  // namespace

std::string RunUniformSearch(MethodRun& run) {
  return RunRandom(run.log, run.method, run.x0, run.seed);
}

}  // namespace petune::tuning::internal
