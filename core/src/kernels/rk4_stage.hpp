// Private to petune::core: one stage of the classical RK4 step, shared by
// the per-follower kernels (follower_kernel.hpp) and the lane kernels
// (lane_kernel.hpp). No Eigen here: the lane kernels' AVX2 translation unit
// must not instantiate Eigen's templates (they would be merged with the
// generic ones at link time).
#pragma once

namespace petune::internal {

// One stage s of the classical RK4 step y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4).
// Each follower applies its part as soon as its k_s is known, with the
// operations of that formula in its order (so the result is the same, bit for
// bit, as forming k1..k4 first and combining them):
//   kFirst:  acc = k1,          out = y + a k1
//   kMiddle: acc = acc + 2 k_s, out = y + a k_s      (s = 2, 3)
//   kLast:   y = y + h6 (acc + k4)
enum class StageKind { kFirst, kMiddle, kLast };
struct StageStep {
  StageKind kind;
  double a;     // h/2 or h: where the next stage evaluates
  double h6;    // h/6 (kLast)
  double a_in;  // where this stage evaluates: 0, h/2, h/2, h (the last stage's a)
};

}  // namespace petune::internal
