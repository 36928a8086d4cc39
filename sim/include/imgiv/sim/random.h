#pragma once
// Rng: a small, fully specified pseudo-random generator (xoshiro256** seeded by splitmix64,
// Blackman & Vigna 2018) with its own normal deviates (Marsaglia's polar method), so that a
// seed gives the same numbers with any standard library: std::normal_distribution is
// implementation-defined, this is not. Each sensor draws from its own stream, so that e.g.
// adding images does not change the GNSS noise.
#include <cstdint>

namespace imgiv::sim {

class Rng {
 public:
  /// A generator for (seed, stream): different streams of one seed are independent.
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);

  std::uint64_t nextU64();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal N(0, 1).
  double gaussian();
  /// Uniform integer in [0, n).
  std::uint64_t uniformInt(std::uint64_t n);

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Named streams of the simulator (one per source of randomness).
enum class RngStream : std::uint64_t {
  kTrajectory = 1,
  kImu = 2,
  kLandmarks = 3,
  kTracks = 4,
  kCameraNoise = 5,
  kGnssNoise = 6,
  kGnssClock = 7,
  kConstellation = 8,
  kImages = 9,
  kFaults = 10,
};
inline Rng makeRng(std::uint64_t seed, RngStream stream) {
  return Rng(seed, static_cast<std::uint64_t>(stream));
}

}  // namespace imgiv::sim
