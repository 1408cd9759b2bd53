// Summary statistics over seeds (see docs/metrics.md for the exact definitions).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace qrecover::stats {

/// Linear-interpolation quantile (the "type 7" of Hyndman & Fan, numpy's default) of an
/// unsorted sample; q in [0, 1]. NaN for an empty sample.
inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) {
    return std::nan("");
  }
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

inline double median(std::vector<double> values) { return quantile(std::move(values), 0.5); }

inline double mean(const std::vector<double>& values) {
  if (values.empty()) {
    return std::nan("");
  }
  double sum = 0.0;
  for (const double v : values) {
    sum += v;
  }
  return sum / static_cast<double>(values.size());
}

/// Sample standard deviation (n - 1); 0 for fewer than two values.
inline double stddev(const std::vector<double>& values) {
  if (values.size() < 2) {
    return 0.0;
  }
  const double m = mean(values);
  double sum_sq = 0.0;
  for (const double v : values) {
    sum_sq += (v - m) * (v - m);
  }
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

struct Interval {
  double lo = std::nan("");
  double hi = std::nan("");
};

inline constexpr double z95 = 1.959963984540054;

/// 95 % confidence interval of the mean, normal approximation: mean +- 1.96 s / sqrt(n).
inline Interval mean_ci95(const std::vector<double>& values) {
  if (values.empty()) {
    return {};
  }
  const double m = mean(values);
  const double half = z95 * stddev(values) / std::sqrt(static_cast<double>(values.size()));
  return {m - half, m + half};
}

/// 95 % Wilson score interval of a proportion `successes / n`.
inline Interval wilson_ci95(std::size_t successes, std::size_t n) {
  if (n == 0) {
    return {};
  }
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(successes) / nn;
  const double z2 = z95 * z95;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z95 / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace qrecover::stats
