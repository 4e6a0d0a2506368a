// Private to petune::tuning: reproducible random points for the search
// methods. Built from the 64-bit engine's bits, never with
// std::uniform_real_distribution, whose output is implementation-defined: a
// seed must give the same run with any standard library.
#pragma once

#include <algorithm>
#include <random>

#include "petune/search/problem.hpp"

namespace petune::tuning::internal {

// U[0, 1) with 53 random bits.
inline double Unit(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

// Uniform in the box [lower, upper].
inline Vector Uniform(std::mt19937_64& engine, const Vector& lower, const Vector& upper) {
  Vector x(lower.size());
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = lower[j] + Unit(engine) * (upper[j] - lower[j]);
  return x;
}

// Uniform within ± `spread` × each range around `centre`, clipped to the box.
inline Vector Near(std::mt19937_64& engine, const Vector& centre, const Vector& lower,
                   const Vector& upper, double spread) {
  Vector x(lower.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double u = 2.0 * Unit(engine) - 1.0;
    x[j] = std::clamp(centre[j] + spread * u * (upper[j] - lower[j]), lower[j], upper[j]);
  }
  return x;
}

}  // namespace petune::tuning::internal
