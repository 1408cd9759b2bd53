// Learning-rate schedules. Each gives alpha in (0, 1] from the number of completed training
// episodes and the number of earlier updates of the (state, action) pair being updated
// (the concept qrecover::LearningRate).
#pragma once

#include "qrecover/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace qrecover {

namespace detail {
inline void require_alpha(double alpha, const char* name) {
  require_parameter(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0, name, alpha,
                    "must be in (0, 1]");
}
}  // namespace detail

/// The same alpha for every update.
struct ConstantRate {
  double value = 0.1;

  void validate() const { detail::require_alpha(value, "ConstantRate.value"); }
  double alpha(std::size_t /*episode*/, std::uint64_t /*visits*/) const noexcept { return value; }
};

/// The seed's hand decay: start at `start`, lower by `decrement` every `every_episodes`
/// training episodes, never below `end`.
struct EpisodeDecayRate {
  double start = 0.5;
  double end = 0.1;
  double decrement = 0.1;
  std::size_t every_episodes = 1;

  void validate() const {
    detail::require_alpha(start, "EpisodeDecayRate.start");
    detail::require_alpha(end, "EpisodeDecayRate.end");
    require_parameter(end <= start, "EpisodeDecayRate.end", end,
                      fmt::format("must be <= start = {}", start));
    require_parameter(std::isfinite(decrement) && decrement >= 0.0, "EpisodeDecayRate.decrement",
                      decrement, "must be >= 0");
    require_parameter(every_episodes >= 1, "EpisodeDecayRate.every_episodes", every_episodes,
                      "must be >= 1");
  }
  double alpha(std::size_t episode, std::uint64_t /*visits*/) const noexcept {
    const auto steps = static_cast<double>(episode / every_episodes);
    return std::max(end, start - decrement * steps);
  }
};

/// The seed's "optimised" rate: alpha(n) = max(alpha_min, 1 / (1 + n)^omega) for the n-th
/// update of a pair (n = 0 first). omega = 1 averages every sample; smaller omega forgets faster.
struct VisitCountRate {
  double omega = 1.0;
  double alpha_min = 0.0;

  void validate() const {
    require_parameter(std::isfinite(omega) && omega > 0.0 && omega <= 1.0, "VisitCountRate.omega",
                      omega, "must be in (0, 1]");
    require_parameter(std::isfinite(alpha_min) && alpha_min >= 0.0 && alpha_min <= 1.0,
                      "VisitCountRate.alpha_min", alpha_min, "must be in [0, 1]");
  }
  double alpha(std::size_t /*episode*/, std::uint64_t visits) const noexcept {
    const double n1 = 1.0 + static_cast<double>(visits);
    const double rate = omega == 1.0 ? 1.0 / n1 : std::pow(n1, -omega);
    return std::max(alpha_min, rate);
  }
};

}  // namespace qrecover
