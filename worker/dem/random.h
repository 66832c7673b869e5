#pragma once
// A random stream that gives the same numbers on every platform (std:: distributions may not), so a
// run is reproducible from its scene and seed. Each use draws from its own stream of the seed.
#include <cstdint>
#include <random>

namespace pipeflow::dem {

enum class RandomStream : std::uint64_t { placement = 1, texture = 2 };

class Random {
 public:
  Random(std::uint64_t seed, RandomStream stream)
      : engine_(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(stream)) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace pipeflow::dem
