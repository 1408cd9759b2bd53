// Equal-width bins over [lo, hi); values outside fall in the first or last bin.
#pragma once

#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/state/edge_binner.hpp"

#include <cmath>
#include <cstddef>

namespace qrecover {

/// `bins` bins of width (hi - lo) / bins; bin 0 also takes everything below lo and the last bin
/// everything at or above hi. Edges are lo + k * width for k = 1 .. bins-1, and a value exactly
/// on an edge belongs to the bin above it, as in EdgeBinner.
template <int Bins = Dynamic>
class UniformBinner {
public:
  static constexpr int static_bins = Bins;

  UniformBinner(double lo, double hi, std::size_t bins = Bins == Dynamic ? 0 : Bins)
      : lo_(lo), hi_(hi), bins_(bins) {
    require_parameter(std::isfinite(lo), "UniformBinner.lo", lo, "must be finite");
    require_parameter(std::isfinite(hi) && hi > lo, "UniformBinner.hi", hi,
                      fmt::format("must be finite and greater than lo = {}", lo));
    require_count<Bins>("UniformBinner.bins", bins);
    width_ = (hi - lo) / static_cast<double>(bins);
    // hi - lo can overflow, and a tiny range over many bins can underflow to zero width.
    require_parameter(
        std::isfinite(width_) && width_ > 0.0, "UniformBinner width (hi - lo) / bins", width_,
        fmt::format("must be finite and > 0 (lo = {}, hi = {}, bins = {})", lo, hi, bins));
  }

  std::size_t bin_count() const noexcept { return bins_; }
  double lo() const noexcept { return lo_; }
  double hi() const noexcept { return hi_; }
  /// Lower edge of bin k (k = 1 .. bins-1).
  double edge(std::size_t k) const noexcept { return lo_ + static_cast<double>(k) * width_; }

  std::size_t bin(double value) const {
    if (!std::isfinite(value)) {
      detail::throw_non_finite_bin_input(value);
    }
    const double position = std::floor((value - lo_) / width_);
    std::size_t index = 0;
    if (position > 0.0) {
      index = position >= static_cast<double>(bins_ - 1) ? bins_ - 1
                                                         : static_cast<std::size_t>(position);
    }
    // The division can round across an edge; settle against the edges themselves.
    if (index > 0 && value < edge(index)) {
      --index;
    } else if (index + 1 < bins_ && value >= edge(index + 1)) {
      ++index;
    }
    return index;
  }

private:
  double lo_;
  double hi_;
  std::size_t bins_;
  double width_ = 1.0;
};

}  // namespace qrecover
