// Private to petune::tuning's methods: an owned NLopt solver and the
// configuration every NLopt solve of a method shares (bounds, initial step
// as a fraction of each range, tolerances, population, evaluation limit):
// nlopt.cpp's methods and memetic.cpp's local solves.
#pragma once

#include <nlopt.h>

#include <algorithm>
#include <cstdint>

#include "petune/core/errors.hpp"
#include "petune/search/method_spec.hpp"
#include "petune/search/problem.hpp"

namespace petune::tuning::internal {

class Opt {
 public:
  Opt(nlopt_algorithm a, unsigned n) : opt_(nlopt_create(a, n)) {
    if (opt_ == nullptr) throw Error("NLopt: cannot create the solver");
  }
  ~Opt() { nlopt_destroy(opt_); }
  Opt(const Opt&) = delete;
  Opt& operator=(const Opt&) = delete;
  nlopt_opt get() const { return opt_; }

 private:
  nlopt_opt opt_;
};

inline void Configure(nlopt_opt opt, const TuningProblem& problem, const MethodSpec& m,
                      std::int64_t maxeval) {
  const auto [lb, ub] = problem.get_bounds();
  nlopt_set_lower_bounds(opt, lb.data());
  nlopt_set_upper_bounds(opt, ub.data());
  Vector step(lb.size());
  for (std::size_t k = 0; k < lb.size(); ++k) step[k] = m.initial_step * (ub[k] - lb[k]);
  nlopt_set_initial_step(opt, step.data());
  if (m.xtol_rel > 0) nlopt_set_xtol_rel(opt, m.xtol_rel);
  if (m.ftol_rel > 0) nlopt_set_ftol_rel(opt, m.ftol_rel);
  if (m.population > 0) nlopt_set_population(opt, static_cast<unsigned>(m.population));
  nlopt_set_maxeval(opt, static_cast<int>(std::min<std::int64_t>(maxeval, 1 << 30)));
}

}  // namespace petune::tuning::internal
