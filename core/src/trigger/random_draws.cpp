#include "trigger/random_draws.hpp"

#include <cmath>
#include <numbers>

namespace petune::internal {

void DrawNoise(const Simulator::Impl& s, int i, FollowerHeld& h) {
  const SimulationOptions& o = s.problem.simulation;
  const double sigma = o.measurement_noise;
  const std::uint64_t stream = static_cast<std::uint64_t>(i);
  for (Index k = 0; k < h.noise.size(); ++k) {
    const double u1 = Uniform01(o.noise_seed, stream, h.noise_draws++);
    if (o.noise_distribution == NoiseDistribution::kUniform) {
      h.noise[k] = sigma * (2.0 * u1 - 1.0);
    } else {
      const double u2 = Uniform01(o.noise_seed, stream, h.noise_draws++);
      h.noise[k] = sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }
  }
}

}  // namespace petune::internal
