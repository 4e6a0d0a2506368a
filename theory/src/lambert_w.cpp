#include "petune/theory/internal/lambert_w.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "petune/core/errors.hpp"

namespace petune::theory {

namespace {

// Starting guess for Halley's iteration, accurate enough that a handful of
// steps reach full precision everywhere on [−1/e, ∞).
double InitialGuess(double x) {
  constexpr double kE = 2.718281828459045;
  if (x < -0.25) {
    // Series about the branch point: W = −1 + p − p²/3 + 11p³/72, p = √(2(ex + 1)).
    const double p = std::sqrt(std::max(0.0, 2.0 * (kE * x + 1.0)));
    return -1.0 + p * (1.0 + p * (-1.0 / 3.0 + p * 11.0 / 72.0));
  }
  if (x < 3.0) return std::log1p(x) * (1.0 - std::log1p(std::log1p(x)) / (2.0 + std::log1p(x)));
  const double l1 = std::log(x);
  const double l2 = std::log(l1);
  return l1 - l2 + l2 / l1;
}

}  // namespace

double LambertW0(double x) {
  constexpr double kMinusInvE = -0.36787944117144233;
  if (std::isnan(x) || x < kMinusInvE) {
    throw InputError("", "Lambert W0 is defined for x >= -1/e only");
  }
  if (x == 0.0) return 0.0;
  if (std::isinf(x)) return std::numeric_limits<double>::infinity();
  if (x - kMinusInvE < 1e-300) return -1.0;
  // Tiny |x|: W(x) = x − x² + 3x³/2 − …; Halley would only reproduce this.
  if (std::fabs(x) < 1e-8) return x * (1.0 - x * (1.0 - 1.5 * x));

  double w = InitialGuess(x);
  for (int iteration = 0; iteration < 64; ++iteration) {
    const double ew = std::exp(w);
    const double f = w * ew - x;
    const double wp1 = w + 1.0;
    if (wp1 == 0.0) break;  // at the branch point itself
    // Halley: w ← w − f / (e^w (w + 1) − (w + 2) f / (2w + 2)).
    const double step = f / (ew * wp1 - (w + 2.0) * f / (2.0 * wp1));
    w -= step;
    if (std::fabs(step) <= 4.0 * std::numeric_limits<double>::epsilon() * (1.0 + std::fabs(w))) {
      break;
    }
  }
  return w;
}

}  // namespace petune::theory
