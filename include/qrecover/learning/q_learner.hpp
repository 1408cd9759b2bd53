// The one-step Q-learning (Bellman) update.
#pragma once

#include "qrecover/concepts.hpp"
#include "qrecover/error.hpp"
#include "qrecover/learning/learning_rate.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace qrecover {

struct QLearningParams {
  double gamma = 0.0;  ///< discount in [0, 1]; 0 is the seed's basic setting

  void validate() const {
    require_parameter(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "QLearningParams.gamma",
                      gamma, "must be in [0, 1]");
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

template <QRECOVER_CONCEPT(LearningRate) Rate = VisitCountRate>
class QLearner {
public:
  explicit QLearner(QLearningParams params = {}, Rate rate = {})
      : params_(params), rate_(std::move(rate)) {
    params_.validate();
    rate_.validate();
  }

  /// Q(s,a) += alpha * (r + gamma * (terminated ? 0 : max_a' Q(s',a')) - Q(s,a)),
  /// with alpha from the schedule; counts the visit. Returns the TD error.
  template <QRECOVER_CONCEPT(ValueTable) Table>
  double update(Table& table, const Transition& t, std::size_t episode) const {
    const double bootstrap = t.terminated ? 0.0 : params_.gamma * table.max_value(t.next_state);
    auto entry = table.entry(t.state, t.action);  // both indices checked here, once
    const double old_value = entry.value();
    const double td_error = t.reward + bootstrap - old_value;
    const double updated = old_value + rate_.alpha(episode, entry.visits()) * td_error;
    // A non-finite reward makes `updated` non-finite too, so one test covers both it and an
    // overflow. A refused update leaves value and visit count as they were.
    if (!entry.record_update(updated)) {
      throw_non_finite_update(t.reward, t.state, t.action, updated);
    }
    return td_error;
  }

  const QLearningParams& params() const noexcept { return params_; }
  const Rate& rate() const noexcept { return rate_; }

private:
  // Scalars by value, out of the hot path: names the reward if it was the cause.
  [[noreturn]] static void throw_non_finite_update(double reward, std::size_t s, std::size_t a,
                                                   double updated) {
    if (!std::isfinite(reward)) {
      throw_invalid_input("reward", reward, "must be finite");
    }
    throw_invalid_input(fmt::format("Q({}, {})", s, a), updated, "must be finite");
  }

  QLearningParams params_;
  Rate rate_;
};

}  // namespace qrecover
