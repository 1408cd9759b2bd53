// Plain, qrecover-free building blocks shared by the raw baselines and the reference replays:
// a hand-written xoshiro256** (seeded like qrecover::Rng so both draw the same numbers), the
// seed's bin edges and turn rates, and the toy environment every step benchmark drives.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace qrbench {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGamma = 0.5;             // the seed's optimised discount
inline constexpr std::size_t kEpisode = 5;        // schedules are evaluated at this episode
inline constexpr std::size_t kStreamSize = 4096;  // power of two: index with & (size - 1)
inline constexpr std::size_t kStreamMask = kStreamSize - 1;
inline constexpr std::uint64_t kSeed = 20190601;

constexpr double plain_deg_to_rad(double deg) { return deg * (kPi / 180.0); }

/// xoshiro256** seeded through splitmix64, written out by hand.
struct PlainRng {
  std::uint64_t s[4];

  explicit PlainRng(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& word : s) {
      x += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31U);
    }
  }
  static std::uint64_t rotl(std::uint64_t x, unsigned k) { return (x << k) | (x >> (64U - k)); }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s[1] * 5U, 7U) * 9U;
    const std::uint64_t t = s[1] << 17U;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45U);
    return result;
  }
  /// Uniform in [0, n): Lemire's multiply-shift on the top 32 bits, with rejection.
  std::uint32_t index(std::uint32_t n) {
    std::uint64_t m = (next() >> 32U) * n;
    auto low = static_cast<std::uint32_t>(m);
    if (low < n) {
      const std::uint32_t threshold = static_cast<std::uint32_t>(-n) % n;
      while (low < threshold) {
        m = (next() >> 32U) * n;
        low = static_cast<std::uint32_t>(m);
      }
    }
    return static_cast<std::uint32_t>(m >> 32U);
  }
  double unit() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }
};

/// The seed's nine combined-angle edges: -20 .. 20 deg in steps of 5 (10 bins).
inline constexpr int kAngleBins = 10;
inline const double* seed_edges() {
  static const double edges[kAngleBins - 1] = {
      plain_deg_to_rad(-20.0), plain_deg_to_rad(-15.0), plain_deg_to_rad(-10.0),
      plain_deg_to_rad(-5.0),  plain_deg_to_rad(0.0),   plain_deg_to_rad(5.0),
      plain_deg_to_rad(10.0),  plain_deg_to_rad(15.0),  plain_deg_to_rad(20.0)};
  return edges;
}

/// `bins - 1` combined-angle edges (rad) evenly spread over (-25, 25) deg: for 10 bins the
/// seed's own (-20 .. 20 in steps of 5), for 40 bins steps of 1.25 deg.
inline std::vector<double> angle_edges_rad(int bins) {
  if (bins == kAngleBins) {
    return std::vector<double>(seed_edges(), seed_edges() + (kAngleBins - 1));
  }
  std::vector<double> edges(static_cast<std::size_t>(bins - 1));
  for (int k = 1; k < bins; ++k) {
    edges[static_cast<std::size_t>(k - 1)] = plain_deg_to_rad(-25.0 + 50.0 * k / bins);
  }
  return edges;
}

/// Turn rates in deg/s: the seed's nine, or `count` evenly spread over [-50, 50].
inline std::vector<double> turn_rates_deg(std::size_t count) {
  if (count == 9) {
    return {-50, -25, -15, -5, 0, 5, 15, 25, 50};
  }
  std::vector<double> rates(count);
  for (std::size_t i = 0; i < count; ++i) {
    rates[i] = -50.0 + 100.0 * static_cast<double>(i) / static_cast<double>(count - 1);
  }
  return rates;
}
inline std::vector<double> turn_rates_rad(std::size_t count) {
  std::vector<double> rates = turn_rates_deg(count);
  for (double& r : rates) {
    r = plain_deg_to_rad(r);
  }
  return rates;
}

/// A repeating stream of disturbances (rad) drawn once from `seed`.
inline std::vector<double> make_noise(std::uint64_t seed) {
  PlainRng rng(seed);
  std::vector<double> noise(kStreamSize);
  for (double& n : noise) {
    n = (rng.unit() - 0.5) * 0.6;
  }
  return noise;
}

/// The toy environment: the combined angle decays, the turn pushes it, a disturbance shakes it.
inline double toy_next_angle(double angle, double turn_rad_s, double noise) {
  return 0.8 * angle - 0.1 * turn_rad_s + noise;
}

/// Which explorer a benchmark exercises.
enum class ExplorerKind { uniform, least_visited, epsilon_greedy, greedy };

inline const char* explorer_name(ExplorerKind k) {
  switch (k) {
    case ExplorerKind::uniform:
      return "uniform";
    case ExplorerKind::least_visited:
      return "least_visited";
    case ExplorerKind::epsilon_greedy:
      return "epsilon_greedy";
    case ExplorerKind::greedy:
      return "greedy";
  }
  return "?";
}

/// epsilon at kEpisode with qrecover's default schedule (start 0.3, decay 0.85, min 0.02).
inline double plain_epsilon() {
  const double e = 0.3 * std::pow(0.85, static_cast<double>(kEpisode));
  return e > 0.02 ? e : 0.02;
}

}  // namespace qrbench
