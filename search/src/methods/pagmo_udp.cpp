#include "petune/search/internal/pagmo_udp.hpp"

#include <utility>

namespace petune::tuning::internal {

Vector TiedMap::Expand(const Vector& tied) const {
  Vector x(full_dim_, 0.0);
  for (std::size_t k = 0; k < source_.size(); ++k)
    for (std::size_t j : source_[k]) x[j] = tied[k];
  return x;
}

Vector TiedMap::Project(const Vector& full) const {
  Vector t(source_.size(), 0.0);
  for (std::size_t k = 0; k < source_.size(); ++k) {
    for (std::size_t j : source_[k]) t[k] += full[j];
    t[k] /= static_cast<double>(source_[k].size());
  }
  return t;
}

Vector FitnessRule::Objectives(const EvaluationRecord* r) const {
  Vector f(nobj, failure);
  if (r == nullptr) return f;
  const Vector& fit = r->detail.fitness;
  const double violation = ConstraintViolation(fit, nobj);
  for (std::size_t k = 0; k < nobj && k < fit.size(); ++k) {
    double v = std::isfinite(fit[k]) ? std::min(fit[k], failure) : failure;
    if (violation > tolerance) v += failure * std::min(1.0, violation);
    f[k] = v;
  }
  return f;
}

pagmo::vector_double LogUdp::batch_fitness(const pagmo::vector_double& dvs) const {
  const std::size_t dim = lower.size();
  const std::size_t n = dim == 0 ? 0 : dvs.size() / dim;
  std::vector<Vector> xs(n);
  for (std::size_t i = 0; i < n; ++i)
    xs[i] = ToFull(Vector(dvs.begin() + static_cast<std::ptrdiff_t>(i * dim),
                          dvs.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim)));
  const std::vector<const EvaluationRecord*> r = log->Evaluate(xs);
  pagmo::vector_double out;
  out.reserve(n * rule.nobj);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector f = rule.Objectives(i < r.size() ? r[i] : nullptr);
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

}  // namespace petune::tuning::internal
