// proxima/core/random.hpp: the seeded generator every stochastic call takes.
//
// xoshiro256** (Blackman & Vigna 2018) seeded through splitmix64. A generator is identified by a
// (seed, stream) pair: Rng(seed, i) for i = 0, 1, ... are independent streams, which is how parallel
// code stays deterministic whatever the number of threads (work item i always draws from stream i).
// The conversions to uniform and normal variates are written here, not taken from <random>, whose
// distributions differ between standard libraries.
#pragma once

#include <cmath>
#include <cstdint>

#include "proxima/core/exception.hpp"

namespace proxima {

class Rng {
 public:
  using result_type = std::uint64_t;

  explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) { reseed(seed, stream); }

  void reseed(std::uint64_t seed, std::uint64_t stream = 0) {
    std::uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
    std::uint64_t y = stream + 0x632BE59BD9B4E019ull;
    x = splitmix64(x) ^ splitmix64(y);
    for (auto& si : s_) si = splitmix64(x);
    has_spare_ = false;
  }

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type(0); }

  /// The next 64 random bits.
  result_type operator()() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return double((*this)() >> 11) * 0x1.0p-53; }

  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

  /// Uniform integer in [0, n), unbiased (rejects the 2^64 mod n lowest draws); ValueError for n = 0.
  std::uint64_t index(std::uint64_t n) {
    PROXIMA_CHECK(n > 0, ValueError, "Rng::index: n = 0, expected n > 0 (an index in [0, n))");
    const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    std::uint64_t r;
    do {
      r = (*this)();
    } while (r < threshold);
    return r % n;
  }

  /// Standard normal variate (Marsaglia's polar method; the second variate is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace proxima
