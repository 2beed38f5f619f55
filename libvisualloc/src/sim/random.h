// Random numbers for the simulator (internal): std::mt19937_64 with our own
// uniform and normal sampling, so that a seed gives the same dataset with
// any standard library. Independent streams come from deriveSeed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace visualloc {
namespace sim_internal {

using Rng = std::mt19937_64;

// Uniform in [0, 1), 53 random bits.
inline double uniform01(Rng& g) { return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0); }
inline double uniform(Rng& g, double lo, double hi) { return lo + (hi - lo) * uniform01(g); }

// Standard normal (Box-Muller, one value per call).
inline double gaussian(Rng& g) {
  const double u1 = 1.0 - uniform01(g);  // (0, 1]
  const double u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// Two / three standard normals as a vector, drawn in a fixed order: the last
// component first. Never write Eigen::Vector2d(gaussian(g), gaussian(g)): a
// function's arguments are evaluated in an unspecified order (gcc right to
// left, clang left to right), so one seed gave two datasets, one per
// compiler. The order here is gcc's, the one every figure was measured in.
inline Eigen::Vector2d gaussian2(Rng& g) {
  const double y = gaussian(g);
  const double x = gaussian(g);
  return {x, y};
}
inline Eigen::Vector3d gaussian3(Rng& g) {
  const double z = gaussian(g);
  const double y = gaussian(g);
  const double x = gaussian(g);
  return {x, y, z};
}

// A seed for stream `stream` of a run seeded with `seed` (splitmix64).
inline std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace sim_internal
}  // namespace visualloc
