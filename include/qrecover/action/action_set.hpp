// The discrete velocity commands the learner chooses from. SI units inside: m/s and rad/s.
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

/// A velocity command: forward speed (m/s) and turn rate (rad/s, > 0 counter-clockwise).
struct VelocityCommand {
  double linear = 0.0;
  double angular = 0.0;

  friend constexpr bool operator==(const VelocityCommand& a, const VelocityCommand& b) noexcept {
    return a.linear == b.linear && a.angular == b.angular;
  }
  friend constexpr bool operator!=(const VelocityCommand& a, const VelocityCommand& b) noexcept {
    return !(a == b);
  }
};

inline constexpr VelocityCommand stop_command{0.0, 0.0};

/// An indexed set of velocity commands; N actions fixed at compile time or Dynamic.
template <int N = Dynamic>
class ActionSet {
  static_assert(N == Dynamic || N >= 1, "an ActionSet needs at least one action");

public:
  static constexpr int static_actions = N;
  using Commands = SizedStorage<VelocityCommand, N>;

  explicit ActionSet(const Commands& commands) : commands_(commands) { validate(); }
  ActionSet(std::initializer_list<VelocityCommand> commands) {
    if constexpr (N == Dynamic) {
      commands_.assign(commands.begin(), commands.end());
    } else {
      // A plain if around a [[noreturn]] throw, so the compiler sees the copy stays in bounds.
      if (commands.size() != commands_.size()) {
        throw_invalid_parameter("ActionSet.size()", commands.size(), fmt::format("must be {}", N));
      }
      std::size_t i = 0;
      for (const auto& c : commands) {
        commands_[i++] = c;
      }
    }
    validate();
  }

  /// All actions share `linear_m_s`; turn rates are given in deg/s.
  template <class Range>
  static ActionSet from_angular_deg(const Range& angular_deg_s, double linear_m_s) {
    Commands commands{};
    if constexpr (N == Dynamic) {
      commands.resize(angular_deg_s.size());
    } else {
      if (angular_deg_s.size() != commands.size()) {
        throw_invalid_parameter("ActionSet.angular_deg_s.size()", angular_deg_s.size(),
                                fmt::format("must be {}", N));
      }
    }
    std::size_t i = 0;
    for (const double deg : angular_deg_s) {
      commands[i++] = {linear_m_s, deg_to_rad(deg)};
    }
    return ActionSet(commands);
  }

  std::size_t size() const noexcept { return commands_.size(); }
  const VelocityCommand& operator[](std::size_t i) const noexcept { return commands_[i]; }
  const VelocityCommand& at(std::size_t i) const {
    if (i >= commands_.size()) {
      throw_invalid_input("action index", i, fmt::format("must be < {}", size()));
    }
    return commands_[i];
  }
  const Commands& commands() const noexcept { return commands_; }

  /// Index of the most clockwise (most negative) turn rate.
  std::size_t most_clockwise() const noexcept { return clockwise_; }
  /// Index of the most counter-clockwise (most positive) turn rate.
  std::size_t most_counter_clockwise() const noexcept { return counter_clockwise_; }
  /// Index of the turn rate closest to zero (the "previous action" before any command).
  std::size_t neutral() const noexcept { return neutral_; }

private:
  void validate() {
    require_parameter(!commands_.empty(), "ActionSet.size()", commands_.size(),
                      "must hold at least one action");
    for (std::size_t i = 0; i < commands_.size(); ++i) {
      const VelocityCommand& c = commands_[i];
      require_parameter(std::isfinite(c.linear), fmt::format("ActionSet[{}].linear", i), c.linear,
                        "must be finite");
      require_parameter(std::isfinite(c.angular), fmt::format("ActionSet[{}].angular", i),
                        c.angular, "must be finite");
      if (c.angular < commands_[clockwise_].angular) {
        clockwise_ = i;
      }
      if (c.angular > commands_[counter_clockwise_].angular) {
        counter_clockwise_ = i;
      }
      if (std::fabs(c.angular) < std::fabs(commands_[neutral_].angular)) {
        neutral_ = i;
      }
    }
  }
  Commands commands_{};
  std::size_t clockwise_ = 0;
  std::size_t counter_clockwise_ = 0;
  std::size_t neutral_ = 0;
};

/// The seed report's 9 turn rates {-50, -25, -15, -5, 0, 5, 15, 25, 50} deg/s.
using SeedActionSet = ActionSet<9>;

inline constexpr std::array<double, 9> seed_turn_rates_deg_s{-50, -25, -15, -5, 0, 5, 15, 25, 50};

inline SeedActionSet seed_actions(double linear_m_s = 0.2) {
  return SeedActionSet::from_angular_deg(seed_turn_rates_deg_s, linear_m_s);
}

}  // namespace qrecover
