// Combines two dimensions into one state index: outer * inner_count + inner.
#pragma once

#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"

#include <cstddef>
#include <utility>

namespace qrecover {

/// A dimension that is already a small index, such as "the previous action" (0 .. Count-1).
template <int Count = Dynamic>
class IndexDimension {
public:
  static constexpr int static_bins = Count;

  explicit IndexDimension(std::size_t count = Count == Dynamic ? 0 : Count) : count_(count) {
    require_count<Count>("IndexDimension.count", count);
  }
  std::size_t bin_count() const noexcept { return count_; }
  std::size_t bin(std::size_t index) const {
    if (index >= count_) {
      throw_invalid_input("IndexDimension index", index, fmt::format("must be < {}", count_));
    }
    return index;
  }

private:
  std::size_t count_;
};

namespace detail {
constexpr int product_size(int a, int b) { return a == Dynamic || b == Dynamic ? Dynamic : a * b; }
}  // namespace detail

/// The state index of (a, b) is outer.bin(a) * inner.bin_count() + inner.bin(b).
template <class Outer, class Inner>
class ProductBinner {
public:
  static constexpr int static_bins = detail::product_size(Outer::static_bins, Inner::static_bins);

  ProductBinner(Outer outer, Inner inner) : outer_(std::move(outer)), inner_(std::move(inner)) {}

  std::size_t bin_count() const noexcept { return outer_.bin_count() * inner_.bin_count(); }

  template <class A, class B>
  std::size_t bin(const A& outer_value, const B& inner_value) const {
    return outer_.bin(outer_value) * inner_.bin_count() + inner_.bin(inner_value);
  }
  /// Splits a state index back into (outer bin, inner bin); throws InvalidInput when
  /// state >= bin_count().
  std::pair<std::size_t, std::size_t> split(std::size_t state) const {
    if (state >= bin_count()) {
      throw_invalid_input("ProductBinner state", state, fmt::format("must be < {}", bin_count()));
    }
    return {state / inner_.bin_count(), state % inner_.bin_count()};
  }
  const Outer& outer() const noexcept { return outer_; }
  const Inner& inner() const noexcept { return inner_; }

private:
  Outer outer_;
  Inner inner_;
};

}  // namespace qrecover
