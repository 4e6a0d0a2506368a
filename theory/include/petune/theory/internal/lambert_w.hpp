// Internal to petune's own targets, not installed (docs/library.md).
// The principal branch W0 of the Lambert W function (w e^w = x), used for the
// closed-form largest sampling period of eq:16-1 and eq:16-1-2-1.
#pragma once

namespace petune::theory {

// W0(x) for x ≥ −1/e (W0(−1/e) = −1, W0(0) = 0, W0(e) = 1). Halley's
// iteration from a branch-point series / logarithmic starting guess, to
// full double precision. Throws petune::InputError for x < −1/e or NaN;
// returns +inf for x = +inf.
double LambertW0(double x);

}  // namespace petune::theory
