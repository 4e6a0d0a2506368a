// Private to petune::core: the random draws of the robustness options
// (docs/robustness.md): counter-based, a draw is a hash of (seed, stream,
// count), so it depends on them alone, not on the order in which followers
// or runs draw.
#pragma once

#include <cstdint>

#include "simulator/simulator_impl.hpp"

namespace petune::internal {

// splitmix64's finaliser (Steele, Lea, Flood 2014).
inline std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform on (0, 1), 53 bits.
inline double Uniform01(double seed, std::uint64_t stream, std::uint64_t count) {
  const std::uint64_t z = Mix(Mix(Mix(static_cast<std::uint64_t>(seed)) ^ stream) ^ count);
  return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
}

// The draws' stream of channel ch on link or follower `index` (losses and
// delays; the measurement noise of follower i is stream i).
inline std::uint64_t DrawStream(Channel ch, int index) {
  return (static_cast<std::uint64_t>(static_cast<int>(ch) + 1) << 32) |
         static_cast<std::uint32_t>(index);
}

// The noise of follower i's current sensor instant into h.noise (per
// component: N(0, σ²) by Box–Muller, or U(−σ, σ); SimulationOptions::
// measurement_noise, noise_distribution, noise_seed).
void DrawNoise(const Simulator::Impl& s, int i, FollowerHeld& h);

}  // namespace petune::internal
