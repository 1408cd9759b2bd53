// The one-step Q-learning (Bellman) update.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/learning/learning_rate.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace qrecover {

struct QLearningParams {
  double gamma = 0.0;  ///< discount in [0, 1]; 0 is the seed's basic setting

  void validate() const {
    detail::require_parameter(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0,
                              "QLearningParams.gamma", gamma, "must be in [0, 1]");
  }
};

/// One transition. `terminated` means the goal was reached: the value beyond it is zero.
/// A transition cut by a step cap (truncated) is NOT terminated and still bootstraps.
struct Transition {
  std::size_t state = 0;
  std::size_t action = 0;
  double reward = 0.0;
  std::size_t next_state = 0;
  bool terminated = false;
};

template <class Rate = VisitCountRate>
class QLearner {
public:
  explicit QLearner(QLearningParams params = {}, Rate rate = {})
      : params_(params), rate_(std::move(rate)) {
    params_.validate();
    rate_.validate();
  }

  /// Q(s,a) += alpha * (r + gamma * (terminated ? 0 : max_a' Q(s',a')) - Q(s,a)),
  /// with alpha from the schedule; counts the visit. Returns the TD error.
  template <class Table>
  double update(Table& table, const Transition& t, std::size_t episode) const {
    const double bootstrap = t.terminated ? 0.0 : params_.gamma * table.max_value(t.next_state);
    auto entry = table.entry(t.state, t.action);  // both indices checked here, once
    const double old_value = entry.value();
    const double td_error = t.reward + bootstrap - old_value;
    const double updated = old_value + alpha(episode, entry.visits()) * td_error;
    // A non-finite reward makes `updated` non-finite too, so one test on the hot path covers
    // both it and an overflow. A refused update leaves value and visit count as they were.
    if (!entry.record_update(updated)) {
      throw_non_finite_update(t.reward, t.state, t.action, updated);
    }
    return td_error;
  }

  const QLearningParams& params() const noexcept { return params_; }
  const Rate& rate() const noexcept { return rate_; }

private:
  // A rate that can say it is exactly 1 / (1 + n) (VisitCountRate) and compute that alone.
  template <class R, class = void>
  struct has_harmonic : std::false_type {};
  template <class R>
  struct has_harmonic<R, std::void_t<decltype(std::declval<const R&>().harmonic()),
                                     decltype(R::harmonic_alpha(std::uint64_t{}))>>
      : std::true_type {};

  static bool harmonic_of(const Rate& rate) noexcept {
    if constexpr (has_harmonic<Rate>::value) {
      return rate.harmonic();
    } else {
      return false;
    }
  }

  // The rate cannot change after construction, so whether it is exactly 1 / (1 + n) is decided
  // once: the common case then skips the rate's parameter tests on every update.
  double alpha(std::size_t episode, std::uint64_t visits) const {
    if constexpr (has_harmonic<Rate>::value) {
      if (harmonic_) {
        return Rate::harmonic_alpha(visits);
      }
    }
    return rate_.alpha(episode, visits);
  }

  // Scalars by value, out of the hot path: names the reward if it was the cause.
  [[noreturn]] static void throw_non_finite_update(double reward, std::size_t s, std::size_t a,
                                                   double updated) {
    if (!std::isfinite(reward)) {
      detail::throw_invalid_input("reward", reward, "must be finite");
    }
    detail::throw_invalid_input(fmt::format("Q({}, {})", s, a), updated, "must be finite");
  }

  QLearningParams params_;
  Rate rate_;
  bool harmonic_ = harmonic_of(rate_);  // after rate_: initialised from it
};

}  // namespace qrecover
