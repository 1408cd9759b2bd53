// The Q table and its visit counts, on Eigen.
//
// With compile-time S and A the storage is a fixed-size Eigen::Matrix (no heap, unrolled row
// reductions); with Dynamic it is sized at construction. Rows are states, stored contiguously,
// so the max over a state's actions reads one cache line or two.
#pragma once

#include "qrecover/concepts.hpp"
#include "qrecover/detail/best_index.hpp"
#include "qrecover/dimension.hpp"
#include "qrecover/error.hpp"
#include "qrecover/random.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>

namespace qrecover {

template <int States = Dynamic, int Actions = Dynamic>
class QTable {
  static_assert(States == Dynamic || States >= 1, "QTable needs at least one state");
  static_assert(Actions == Dynamic || Actions >= 1, "QTable needs at least one action");
  // Eigen forbids a row-major matrix with a single compile-time column.
  static constexpr int storage_order = Actions == 1 ? Eigen::ColMajor : Eigen::RowMajor;

public:
  static constexpr int static_states = States;
  static constexpr int static_actions = Actions;
  using Values = Eigen::Matrix<double, States, Actions, storage_order>;
  using Visits = Eigen::Matrix<std::uint64_t, States, Actions, storage_order>;

  /// Fixed-size tables need no arguments; dynamic ones need their sizes.
  QTable() : QTable(States == Dynamic ? 0 : States, Actions == Dynamic ? 0 : Actions) {}

  QTable(std::size_t states, std::size_t actions) {
    require_parameter(states >= 1, "QTable.states", states, "must be >= 1");
    require_parameter(actions >= 1, "QTable.actions", actions, "must be >= 1");
    if constexpr (States != Dynamic) {
      require_parameter(states == static_cast<std::size_t>(States), "QTable.states", states,
                        fmt::format("must equal the compile-time size {}", States));
    }
    if constexpr (Actions != Dynamic) {
      require_parameter(actions == static_cast<std::size_t>(Actions), "QTable.actions", actions,
                        fmt::format("must equal the compile-time size {}", Actions));
    }
    values_.setZero(static_cast<Eigen::Index>(states), static_cast<Eigen::Index>(actions));
    visits_.setZero(static_cast<Eigen::Index>(states), static_cast<Eigen::Index>(actions));
  }

  std::size_t states() const noexcept { return static_cast<std::size_t>(values_.rows()); }
  std::size_t actions() const noexcept { return static_cast<std::size_t>(values_.cols()); }

  double value(std::size_t s, std::size_t a) const {
    check(s, a);
    return values_(index(s), index(a));
  }
  /// Sets Q(s, a); non-finite values are refused so that no NaN ever enters a table.
  void set_value(std::size_t s, std::size_t a, double v) {
    check(s, a);
    if (!std::isfinite(v)) {
      throw_invalid_input(fmt::format("Q({}, {})", s, a), v, "must be finite");
    }
    values_(index(s), index(a)) = v;
  }
  std::uint64_t visits(std::size_t s, std::size_t a) const {
    check(s, a);
    return visits_(index(s), index(a));
  }
  void set_visits(std::size_t s, std::size_t a, std::uint64_t n) {
    check(s, a);
    visits_(index(s), index(a)) = n;
  }
  /// Counts one more update of (s, a) and returns the count before it.
  std::uint64_t record_visit(std::size_t s, std::size_t a) {
    check(s, a);
    return visits_(index(s), index(a))++;
  }

  /// One (state, action) pair with its indices checked once: what an update reads and writes,
  /// without checking them again on every access. Valid as long as its table.
  class Entry {
  public:
    double value() const noexcept { return *value_; }
    std::uint64_t visits() const noexcept { return *visits_; }

    /// Stores `v` and counts one more visit if `v` is finite; otherwise leaves the entry as it
    /// was and returns false, so that no NaN ever stays in a table.
    bool record_update(double v) noexcept {
      if (!std::isfinite(v)) {
        return false;
      }
      *value_ = v;
      ++*visits_;
      return true;
    }

  private:
    friend class QTable;
    Entry(double& value, std::uint64_t& visits) noexcept : value_(&value), visits_(&visits) {}
    double* value_;
    std::uint64_t* visits_;
  };

  /// The entry of (s, a); throws InvalidInput naming the index that is out of range.
  Entry entry(std::size_t s, std::size_t a) {
    check(s, a);
    return Entry(values_(index(s), index(a)), visits_(index(s), index(a)));
  }

  /// max over actions of Q(s, .).
  double max_value(std::size_t s) const {
    check_state(s);
    if constexpr (Actions != Dynamic) {
      return values_.row(index(s)).maxCoeff();  // unrolled and vectorised
    } else {
      // Eigen's run-time-sized reduction peels for alignment on every call, which costs more
      // than a short row; two running maxima halve the dependency chain instead.
      const double* row = values_.data() + index(s) * values_.cols();
      const Eigen::Index n = values_.cols();
      double even = row[0];
      double odd = row[0];
      Eigen::Index a = 1;
      for (; a + 1 < n; a += 2) {
        even = row[a] > even ? row[a] : even;
        odd = row[a + 1] > odd ? row[a + 1] : odd;
      }
      if (a < n) {
        even = row[a] > even ? row[a] : even;
      }
      return even > odd ? even : odd;
    }
  }

  /// An action with the largest Q(s, .); among exact ties one is drawn uniformly with `rng`
  /// (reservoir sampling: a draw happens only when a tie is met).
  template <QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t greedy_action(std::size_t s, G& rng) const {
    check_state(s);
    const auto row = values_.row(index(s));
    return detail::best_index(
        row.size(), [&row](Eigen::Index a) { return row(a); }, std::greater<>{}, rng);
  }

  /// The largest Q(s, .) among the actions updated at least once in s (all of them when none
  /// was): what was learnt, not an initial value. With optimistic initial values the plain
  /// greedy choice would try an untried action, exploring when it should exploit.
  template <QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t greedy_tried_action(std::size_t s, G& rng) const {
    check_state(s);
    const auto row = values_.row(index(s));
    const auto visits = visits_.row(index(s));
    if ((visits.array() == 0).all()) {
      return greedy_action(s, rng);
    }
    constexpr double untried = -std::numeric_limits<double>::infinity();
    return detail::best_index(
        row.size(), [&](Eigen::Index a) { return visits(a) > 0 ? row(a) : untried; },
        std::greater<>{}, rng);
  }

  /// An action with the fewest visits in state s; ties drawn uniformly with `rng`.
  template <QRECOVER_CONCEPT(RandomGenerator) G>
  std::size_t least_visited_action(std::size_t s, G& rng) const {
    check_state(s);
    const auto row = visits_.row(index(s));
    return detail::best_index(
        row.size(), [&row](Eigen::Index a) { return row(a); }, std::less<>{}, rng);
  }

  const Values& values() const noexcept { return values_; }
  const Visits& visit_counts() const noexcept { return visits_; }

  /// Total number of updates recorded in the table.
  std::uint64_t total_visits() const noexcept { return visits_.sum(); }

  void reset() noexcept {
    values_.setZero();
    visits_.setZero();
  }

private:
  static Eigen::Index index(std::size_t i) noexcept { return static_cast<Eigen::Index>(i); }

  // The checks stay tiny so they inline into every accessor: the compiler then sees the
  // [[noreturn]] throw guard the access (and GCC's -Warray-bounds stays quiet on constant
  // out-of-range indices); the formatting lives out of line.
  void check_state(std::size_t s) const {
    if (s >= states()) {
      throw_bad_index(s, 0);
    }
  }
  void check(std::size_t s, std::size_t a) const {
    if (s >= states() || a >= actions()) {
      throw_bad_index(s, a);
    }
  }
  [[noreturn]] void throw_bad_index(std::size_t s, std::size_t a) const {
    if (s >= states()) {
      throw_invalid_input("state index", s, fmt::format("must be < {}", states()));
    }
    throw_invalid_input("action index", a, fmt::format("must be < {}", actions()));
  }

  Values values_;
  Visits visits_;
};

/// The seed report's 10 x 9 table.
using SeedQTable = QTable<10, 9>;

}  // namespace qrecover
