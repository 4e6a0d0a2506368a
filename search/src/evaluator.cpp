#include "petune/search/evaluator.hpp"

#include <chrono>

namespace petune::tuning {

std::vector<EvaluationDetail> BatchEvaluator::Evaluate(const std::vector<Vector>& xs) const {
  if (backend_ != nullptr && !xs.empty()) return backend_->Evaluate(xs);
  std::vector<EvaluationDetail> out(xs.size());
  pool_.ParallelFor(xs.size(), [&](std::size_t i) {
    const auto start = std::chrono::steady_clock::now();
    out[i] = problem_.Evaluate(xs[i]);
    out[i].wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  });
  return out;
}

}  // namespace petune::tuning
