// Summary statistics over seeds (see docs/metrics.md for the exact definitions).
#pragma once

#include "qrecover/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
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

/// A sample visited in order: `for_each(f)` calls f(double) once per value. The mean, standard
/// deviation and interval below are computed from it value by value, so a sample kept in any
/// form (a vector, per-seed records) gives bit-identical numbers for the same values in the
/// same order.
template <class ForEach>
double mean_of(const ForEach& for_each) {
  std::size_t n = 0;
  double sum = 0.0;
  for_each([&](double v) {
    ++n;
    sum += v;
  });
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

/// Sample standard deviation (n - 1) of a visited sample; 0 for fewer than two values.
template <class ForEach>
double stddev_of(const ForEach& for_each, double mean, std::size_t n) {
  if (n < 2) {
    return 0.0;
  }
  double sum_sq = 0.0;
  for_each([&](double v) { sum_sq += (v - mean) * (v - mean); });
  return std::sqrt(sum_sq / static_cast<double>(n - 1));
}

/// Visits the values of a vector in order.
inline auto each_of(const std::vector<double>& values) {
  return [&values](const auto& f) {
    for (const double v : values) {
      f(v);
    }
  };
}

inline double mean(const std::vector<double>& values) { return mean_of(each_of(values)); }

/// Sample standard deviation (n - 1); 0 for fewer than two values.
inline double stddev(const std::vector<double>& values) {
  return stddev_of(each_of(values), mean(values), values.size());
}

struct Interval {
  double lo = std::nan("");
  double hi = std::nan("");
};

inline constexpr double z95 = 1.959963984540054;

/// 95 % confidence interval of the mean, normal approximation: mean +- 1.96 s / sqrt(n), of a
/// visited sample of n values.
template <class ForEach>
Interval mean_ci95_of(const ForEach& for_each, std::size_t n) {
  if (n == 0) {
    return {};
  }
  const double m = mean_of(for_each);
  const double half = z95 * stddev_of(for_each, m, n) / std::sqrt(static_cast<double>(n));
  return {m - half, m + half};
}

inline Interval mean_ci95(const std::vector<double>& values) {
  return mean_ci95_of(each_of(values), values.size());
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

/// An exact histogram of whole numbers 0..max (training episodes, say): the sample's
/// quantile() and mean() from counts, in memory that grows with max, not with the sample.
/// Both equal quantile() and mean() of the values themselves (sums of whole numbers below
/// 2^53 are exact in any order).
class CountHistogram {
public:
  explicit CountHistogram(std::size_t max_value = 0) : counts_(max_value + 1, 0) {}

  /// Values above max_value() are refused (a logic error of the caller).
  void add(std::size_t value) {
    if (value >= counts_.size()) {
      throw_invalid_input("CountHistogram value", value,
                          fmt::format("must be at most the maximum {}", max_value()));
    }
    ++counts_[value];
    ++n_;
  }
  void merge(const CountHistogram& other) {
    require_parameter(other.counts_.size() == counts_.size(), "CountHistogram maximum",
                      other.max_value(), fmt::format("must equal {} to merge", max_value()));
    for (std::size_t v = 0; v < counts_.size(); ++v) {
      counts_[v] += other.counts_[v];
    }
    n_ += other.n_;
  }

  std::size_t max_value() const noexcept { return counts_.size() - 1; }
  std::uint64_t size() const noexcept { return n_; }
  bool empty() const noexcept { return n_ == 0; }
  std::uint64_t count(std::size_t value) const noexcept {
    return value < counts_.size() ? counts_[value] : 0;
  }

  /// The type-7 quantile, as quantile() of the values; NaN when empty.
  double quantile(double q) const {
    if (n_ == 0) {
      return std::nan("");
    }
    const double position = q * static_cast<double>(n_ - 1);
    const auto below = static_cast<std::uint64_t>(std::floor(position));
    const std::uint64_t above = std::min<std::uint64_t>(below + 1, n_ - 1);
    const double fraction = position - static_cast<double>(below);
    const double lo = static_cast<double>(order_statistic(below));
    const double hi = static_cast<double>(order_statistic(above));
    return lo + fraction * (hi - lo);
  }
  double median() const { return quantile(0.5); }

  double mean() const {
    if (n_ == 0) {
      return std::nan("");
    }
    double sum = 0.0;
    for (std::size_t v = 0; v < counts_.size(); ++v) {
      sum += static_cast<double>(v) * static_cast<double>(counts_[v]);
    }
    return sum / static_cast<double>(n_);
  }

private:
  /// The k-th smallest value (0-based), k < size().
  std::size_t order_statistic(std::uint64_t k) const {
    std::uint64_t seen = 0;
    for (std::size_t v = 0; v < counts_.size(); ++v) {
      seen += counts_[v];
      if (seen > k) {
        return v;
      }
    }
    return max_value();
  }

  std::vector<std::uint64_t> counts_;
  std::uint64_t n_ = 0;
};

}  // namespace qrecover::stats
