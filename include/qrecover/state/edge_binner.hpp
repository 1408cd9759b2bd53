// A binner defined by sorted edges: value x falls in bin i = number of edges <= x.
//
// With edges e0 < e1 < ... < e(n-2) there are n bins: (-inf, e0), [e0, e1), ..., [e(n-2), inf).
// Edges are stored with a compile-time count when `Bins` is fixed (no heap, unrolled scan).
#pragma once

#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/angles.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <type_traits>
#include <vector>

namespace qrecover {

namespace detail {
inline void throw_non_finite_bin_input(double value) {
  throw_invalid_input("binner value", value, "must be finite to fall in a bin");
}
}  // namespace detail

template <int Bins = Dynamic>
class EdgeBinner {
  static_assert(Bins == Dynamic || Bins >= 2, "EdgeBinner needs at least 2 bins (1 edge)");

public:
  static constexpr int static_bins = Bins;
  using Edges = SizedStorage<double, Bins == Dynamic ? Dynamic : Bins - 1>;

  template <int B = Bins, std::enable_if_t<B != Dynamic, int> = 0>
  explicit EdgeBinner(const Edges& edges) : edges_(edges) {
    validate();
  }
  template <class Range, int B = Bins,
            std::enable_if_t<B == Dynamic || !std::is_same_v<Range, Edges>, int> = 0>
  explicit EdgeBinner(const Range& edges) {
    assign(edges.begin(), edges.end(), edges.size());
  }
  EdgeBinner(std::initializer_list<double> edges) {
    assign(edges.begin(), edges.end(), edges.size());
  }

  std::size_t bin_count() const noexcept { return edges_.size() + 1; }
  const Edges& edges() const noexcept { return edges_; }

  /// Bin index of `value`; throws InvalidInput for NaN or infinity.
  std::size_t bin(double value) const {
    if (!std::isfinite(value)) {
      detail::throw_non_finite_bin_input(value);
    }
    std::size_t index = 0;
    for (const double edge : edges_) {
      index += static_cast<std::size_t>(value >= edge);
    }
    return index;
  }

private:
  template <class It>
  void assign(It first, It last, std::size_t count) {
    if constexpr (Bins == Dynamic) {
      edges_.assign(first, last);
    } else {
      require_parameter(count == edges_.size(), "EdgeBinner.edges.size()", count,
                        fmt::format("must be {} for {} bins", edges_.size(), Bins));
      // Bounded by the array too: the compiler cannot tie `count` to the range.
      std::size_t i = 0;
      for (It it = first; it != last && i < edges_.size(); ++it) {
        edges_[i++] = *it;
      }
    }
    validate();
  }
  void validate() const {
    require_parameter(!edges_.empty(), "EdgeBinner.edges.size()", edges_.size(),
                      "needs at least 1 edge");
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      require_parameter(std::isfinite(edges_[i]), fmt::format("EdgeBinner.edges[{}]", i), edges_[i],
                        "must be finite");
      if (i > 0) {
        require_parameter(edges_[i] > edges_[i - 1], fmt::format("EdgeBinner.edges[{}]", i),
                          edges_[i],
                          fmt::format("must be greater than edges[{}] = {} (edges must "
                                      "be strictly increasing)",
                                      i - 1, edges_[i - 1]));
      }
    }
  }
  Edges edges_{};
};

EdgeBinner(std::initializer_list<double>)->EdgeBinner<Dynamic>;

/// The seed report's 10 bins of the combined angle (radians):
/// < -20 deg, [-20, -15), ..., [15, 20), >= 20 deg.
using SeedBinner = EdgeBinner<10>;

inline SeedBinner seed_binner() {
  return SeedBinner(SeedBinner::Edges{deg_to_rad(-20.0), deg_to_rad(-15.0), deg_to_rad(-10.0),
                                      deg_to_rad(-5.0), deg_to_rad(0.0), deg_to_rad(5.0),
                                      deg_to_rad(10.0), deg_to_rad(15.0), deg_to_rad(20.0)});
}

/// Edges given in degrees, stored in radians (for configuration files and command lines).
template <class Range>
EdgeBinner<Dynamic> edge_binner_from_degrees(const Range& degrees) {
  std::vector<double> radians;
  radians.reserve(degrees.size());
  for (const double d : degrees) {
    radians.push_back(deg_to_rad(d));
  }
  return EdgeBinner<Dynamic>(radians);
}

}  // namespace qrecover
