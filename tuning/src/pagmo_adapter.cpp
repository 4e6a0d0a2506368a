#include "pagmo_adapter.hpp"

#include <map>

#include "petune/tuning/space.hpp"

namespace petune::tuning::internal {

TiedMap::TiedMap(const ParameterSpace& full) : full_dim_(full.dimension()) {
  const int N = full.base().system.N();
  // Names are "name", "name[w]", "name.i" or "name.i[w]" (ParameterSpace).
  struct Parsed {
    std::string parameter, index;
  };
  std::vector<Parsed> parsed;
  std::map<std::string, std::map<std::string, int>> width_by_follower;
  for (const std::string& n : full.names()) {
    const std::size_t dot = n.find('.'), bracket = n.find('[');
    Parsed p;
    p.parameter = n.substr(0, std::min(dot, bracket));
    p.index = bracket == std::string::npos ? "" : n.substr(bracket);
    const std::string follower =
        dot == std::string::npos ? "" : n.substr(dot + 1, std::min(bracket, n.size()) - dot - 1);
    ++width_by_follower[p.parameter][follower];
    parsed.push_back(p);
  }
  std::map<std::string, bool> tie;
  for (const FreeParameter& p : full.parameters()) {
    const auto& widths = width_by_follower[p.name];
    bool ok =
        static_cast<int>(p.followers.size()) == N && N > 1 && static_cast<int>(widths.size()) == N;
    for (const auto& [f, w] : widths) ok = ok && w == widths.begin()->second;
    tie[p.name] = ok;
  }
  std::map<std::string, std::size_t> slot;
  for (std::size_t k = 0; k < parsed.size(); ++k) {
    const std::string key =
        tie[parsed[k].parameter] ? parsed[k].parameter + parsed[k].index : full.names()[k];
    auto [it, fresh] = slot.emplace(key, source_.size());
    if (fresh) {
      source_.emplace_back();
      lower_.push_back(full.lower()[k]);
      upper_.push_back(full.upper()[k]);
    }
    source_[it->second].push_back(k);
  }
}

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
