// Deterministic random numbers for the simulator. std::mt19937_64's output is
// fixed by the standard, but std::normal_distribution is not (it differs
// between standard libraries), so the distributions are written out here:
// the same seed gives the same run everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace viwid::sim {

// SplitMix64 finalizer: derives independent stream seeds from one seed.
inline uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Stream ids, one per component, so that components do not share draws.
enum class Stream : uint64_t {
  kPath = 1,
  kOdometry = 2,
  kApLayout = 3,
  kBearing = 100,    // + AP index
  kShadowing = 200,  // + AP index
  kNlos = 300,       // + AP index
  kFading = 400,     // + AP index
  kCsi = 500,        // + AP index
};

inline uint64_t StreamSeed(uint64_t seed, Stream s, uint64_t index = 0) {
  return MixSeed(seed, static_cast<uint64_t>(s) + index);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Box-Muller, both values used).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  double Normal(double sigma) { return sigma * Normal(); }
  double Exponential(double mean) {
    double u = Uniform();
    while (u <= 0.0) u = Uniform();
    return -mean * std::log(u);
  }
  // Log-normal with the given median and σ of the log.
  double LogNormal(double median, double log_sigma) {
    return median * std::exp(log_sigma * Normal());
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  double Sign() { return Uniform() < 0.5 ? -1.0 : 1.0; }
  // Integer in [0, n).
  int Index(int n) {
    const int i = static_cast<int>(Uniform() * n);
    return i < n ? i : n - 1;
  }
  uint64_t Raw() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace viwid::sim
