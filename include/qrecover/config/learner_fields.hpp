// The one list of a LearnerConfig's fields: for each its names (the member, qrecover-sim's flag,
// the ROS parameter, the table file record, the experiment JSON path), help text, unit, range
// and when it means something. validate(), the simulator's flags, the ROS node, table file
// headers and the experiment JSON all walk it, so a new hyperparameter is added here once (and
// to the launch files, which cannot loop: tests/ros/launch_args_test.py checks them).
//
//   qrecover::for_each_learner_field([&](const auto& f) {
//     std::cout << f.name.flag << " = " << f.of(config) << '\n';  // f.of(c): the member of c
//   });
//
// Not in the table: `name` (a learner is chosen by name, --config / ~config, not set field by
// field). Cross-field rules are learner_field_orders below.
#pragma once

#include "qrecover/config/kinds.hpp"
#include "qrecover/error.hpp"
#include "qrecover/training/adaptation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace qrecover {

/// Where a number may lie: from lo to hi, either end excluded when open.
struct Bounds {
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double v) const noexcept {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// "[0, 1]", "(0, 180]".
  std::string text() const {
    return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  }
};

constexpr Bounds closed(double lo, double hi) noexcept { return {lo, hi, false, false}; }
constexpr Bounds open_closed(double lo, double hi) noexcept { return {lo, hi, true, false}; }
constexpr Bounds open(double lo, double hi) noexcept { return {lo, hi, true, true}; }

/// When a field means something. The learner ignores it otherwise, and table files and the
/// experiment JSON leave it out (or say "off", see Field::off_when_inactive).
enum class When {
  always,
  epsilon_greedy,    ///< explorer epsilon-greedy
  count_bonus,       ///< explorer count-bonus or directed
  constant_rate,     ///< rate constant
  decay_rate,        ///< rate episode-decay
  visit_rate,        ///< rate visit-count
  combined_angle,    ///< reward combined-angle
  recovery,          ///< the recovery guard on
  trim,              ///< trim_gain > 0
  acceleration,      ///< a limit known (either > 0) and used: the state predicted under latency
  change_detection,  ///< a change signal other than off
  lane,              ///< a lane (half_width_m > 0)
};

/// The rate schedule whose fields are active under `w`, if `w` is one: qrecover-sim's flags of
/// a schedule select it, and the ROS node refuses them under another.
constexpr std::optional<RateKind> schedule_of(When w) noexcept {
  switch (w) {
    case When::constant_rate:
      return RateKind::constant;
    case When::decay_rate:
      return RateKind::episode_decay;
    case When::visit_rate:
      return RateKind::visit_count;
    default:
      return std::nullopt;
  }
}

template <class Config>
bool is_active(When w, const Config& c) noexcept {
  switch (w) {
    case When::always:
      return true;
    case When::epsilon_greedy:
      return c.explorer == ExplorerKind::epsilon_greedy;
    case When::count_bonus:
      return c.explorer == ExplorerKind::count_bonus || c.explorer == ExplorerKind::directed;
    case When::constant_rate:
    case When::decay_rate:
    case When::visit_rate:
      return c.rate == *schedule_of(w);
    case When::combined_angle:
      return c.reward == RewardKind::combined_angle;
    case When::recovery:
      return c.guard.enabled;
    case When::trim:
      return c.trim_gain > 0.0;
    case When::acceleration:
      return c.predict_state && c.latency_s > 0.0 &&
             (c.linear_accel_m_s2 > 0.0 || c.angular_accel_deg_s2 > 0.0);
    case When::change_detection:
      return c.adaptation.enabled();
    case When::lane:
      return c.lane.enabled();
  }
  return true;
}

/// Where a field's value comes from when nobody sets it.
enum class Default {
  config,  ///< the named configuration's
  /// The robot's: a fact measured on the robot, not a choice of the learner. qrecover-sim tells
  /// the simulated robot's; the ROS node assumes the Magni's under a configuration that uses it.
  robot,
};

/// What a list must hold beyond each item's bounds.
enum class ListOrder { any, increasing, distinct };

/// A field's names, one per consumer. nullptr: that consumer sets or writes it in its own way
/// (said where it does).
struct FieldNames {
  const char* key;     ///< the member, as validate() names it: LearnerConfig.<key>
  const char* flag;    ///< qrecover-sim's flag
  const char* param;   ///< the ROS node's private parameter (~param)
  const char* record;  ///< the table file's hyperparameter record
  const char* json;    ///< the path in the experiment JSON's "config" block ("epsilon/start")
};

/// What every described field has, whichever table it is in: its help, unit and bounds, and
/// where its value lives (`of(owner)`: the member of owner, const or not). T is its type.
template <class T, class Access>
struct FieldDescription {
  using value_type = T;
  const char* help;  ///< what it does, without unit or range (each consumer adds its own)
  const char* unit;  ///< "deg", "m", ...; "" for none
  Bounds bounds;     ///< numbers and counts; every item of a list
  Access access;

  template <class Owner>
  auto& of(Owner& owner) const noexcept {
    return access(owner);
  }
};

/// One field of LearnerConfig: T is its type (double, std::size_t, bool, a kind enum or a list
/// of numbers).
template <class T, class Access>
struct Field : FieldDescription<T, Access> {
  FieldNames name;
  When when;
  ListOrder order;         ///< lists only
  bool off_when_inactive;  ///< inactive, a record says "off" and the JSON false, not nothing
  Default default_from = Default::config;

  template <class Config>
  bool active(const Config& c) const noexcept {
    return is_active(when, c);
  }
};

namespace fields {
template <class Access>
constexpr Field<double, Access> number(FieldNames n, const char* help, const char* unit, Bounds b,
                                       When w, Access a) {
  return {{help, unit, b, a}, n, w, ListOrder::any, false};
}
template <class Access>
constexpr Field<std::size_t, Access> count(FieldNames n, const char* help, Bounds b, When w,
                                           Access a, bool off_when_inactive = false) {
  return {{help, "", b, a}, n, w, ListOrder::any, off_when_inactive};
}
template <class Access>
constexpr Field<bool, Access> boolean(FieldNames n, const char* help, When w, Access a) {
  return {{help, "", Bounds{}, a}, n, w, ListOrder::any, false};
}
template <class Access>
constexpr Field<bool, Access> boolean(FieldNames n, const char* help, Access a) {
  return boolean(n, help, When::always, a);
}
template <class Kind, class Access>
constexpr Field<Kind, Access> kind(FieldNames n, const char* help, Access a) {
  return {{help, "", Bounds{}, a}, n, When::always, ListOrder::any, false};
}
template <class Access>
constexpr Field<std::vector<double>, Access> list(FieldNames n, const char* help, const char* unit,
                                                  Bounds item, ListOrder order, Access a) {
  return {{help, unit, item, a}, n, When::always, order, false};
}
/// `f` with its default taken from the robot (Default::robot).
template <class F>
constexpr F from_robot(F f) {
  f.default_from = Default::robot;
  return f;
}
}  // namespace fields

/// Calls `visit(field)` for every field of LearnerConfig, in the order of the table file's
/// records (the records' order is part of the file format: keep it).
template <class Visit>
void for_each_learner_field(Visit&& visit) {
  using namespace fields;
  using W = When;
  // The table's meaning: the file holds the edges, actions and speed in its own records.
  visit(list(
      {"bin_edges_deg", "--bin-edges-deg", "bin_edges_deg", nullptr, "bin_edges_deg"},
      "Combined-angle bin edges: n edges give n + 1 states", "deg", open(-180, 180),
      ListOrder::increasing, [](auto& c) -> auto& { return c.bin_edges_deg; }));
  visit(list(
      {"actions_deg_s", "--actions-deg-s", "actions_deg_s", nullptr, "actions_deg_s"},
      "Turn rates to choose from", "deg/s", closed(-1000, 1000), ListOrder::distinct,
      [](auto& c) -> auto& { return c.actions_deg_s; }));
  // qrecover-sim: the scenario's --speed, the robot's.
  visit(number(
      {"speed_m_s", nullptr, "speed", nullptr, "speed_m_s"}, "Forward speed of every action", "m/s",
      open_closed(0, 1), W::always, [](auto& c) -> auto& { return c.speed_m_s; }));
  // Exploration.
  visit(kind<ExplorerKind>(
      {"explorer", "--explorer", "explorer", "explorer", "explorer"}, "Exploration while training",
      [](auto& c) -> auto& { return c.explorer; }));
  visit(number(
      {"epsilon.start", "--epsilon-start", "epsilon_start", "epsilon_start", "epsilon/start"},
      "Epsilon-greedy: epsilon = max(min, start * decay^episode)", "", closed(0, 1),
      W::epsilon_greedy, [](auto& c) -> auto& { return c.epsilon.start; }));
  visit(number(
      {"epsilon.decay", "--epsilon-decay", "epsilon_decay", "epsilon_decay", "epsilon/decay"},
      "Epsilon-greedy: decay", "", open_closed(0, 1), W::epsilon_greedy,
      [](auto& c) -> auto& { return c.epsilon.decay; }));
  visit(number(
      {"epsilon.min", "--epsilon-min", "epsilon_min", "epsilon_min", "epsilon/min"},
      "Epsilon-greedy: floor", "", closed(0, 1), W::epsilon_greedy,
      [](auto& c) -> auto& { return c.epsilon.min; }));
  visit(number(
      {"count_bonus.bonus", "--count-bonus", "count_bonus", "count_bonus", "count_bonus"},
      "Count-bonus and directed explorers: the bonus (count-bonus: Q + bonus / sqrt(1 + "
      "updates))",
      "", closed(0, 1000), W::count_bonus, [](auto& c) -> auto& { return c.count_bonus.bonus; }));
  visit(number(
      {"initial_value", "--initial-value", "initial_value", "initial_value", "initial_value"},
      "Every Q value before learning (0: optimistic, the rewards are <= 0)", "",
      closed(-1000, 1000), W::always, [](auto& c) -> auto& { return c.initial_value; }));
  // The learning rate: `rate` picks the schedule, the others set its values.
  visit(kind<RateKind>(
      {"rate", "--rate", "rate", "rate", "rate"}, "Learning-rate schedule",
      [](auto& c) -> auto& { return c.rate; }));
  visit(number(
      {"constant_rate.value", "--alpha", "alpha", "alpha", "alpha"}, "Constant learning rate", "",
      open_closed(0, 1), W::constant_rate, [](auto& c) -> auto& { return c.constant_rate.value; }));
  visit(number(
      {"decay_rate.start", "--alpha-start", "alpha_start", "alpha_start", "alpha/start"},
      "Episode decay: first alpha", "", open_closed(0, 1), W::decay_rate,
      [](auto& c) -> auto& { return c.decay_rate.start; }));
  visit(number(
      {"decay_rate.end", "--alpha-end", "alpha_end", "alpha_end", "alpha/end"},
      "Episode decay: lowest alpha", "", open_closed(0, 1), W::decay_rate,
      [](auto& c) -> auto& { return c.decay_rate.end; }));
  visit(number(
      {"decay_rate.decrement", "--alpha-step", "alpha_step", "alpha_step", "alpha/step"},
      "Episode decay: alpha drops by this much per step", "", closed(0, 1), W::decay_rate,
      [](auto& c) -> auto& { return c.decay_rate.decrement; }));
  visit(count(
      {"decay_rate.every_episodes", "--alpha-every", "alpha_every", "alpha_every_episodes",
       "alpha/every_episodes"},
      "Episode decay: one step every this many training episodes", closed(1, 1000000),
      W::decay_rate, [](auto& c) -> auto& { return c.decay_rate.every_episodes; }));
  visit(number(
      {"visit_rate.omega", "--omega", "omega", "omega", "alpha/omega"},
      "Visit-count rate: alpha = 1 / (1 + n)^omega", "", open_closed(0, 1), W::visit_rate,
      [](auto& c) -> auto& { return c.visit_rate.omega; }));
  visit(number(
      {"visit_rate.alpha_min", "--alpha-min", "alpha_min", "alpha_min", "alpha/alpha_min"},
      "Visit-count rate: lowest alpha", "", closed(0, 1), W::visit_rate,
      [](auto& c) -> auto& { return c.visit_rate.alpha_min; }));
  visit(number(
      {"learning.gamma", "--gamma", "gamma", "gamma", "gamma"}, "Discount factor", "", closed(0, 1),
      W::always, [](auto& c) -> auto& { return c.learning.gamma; }));
  visit(number(
      {"angle.lookahead_m", "--lookahead", "lookahead_m", "lookahead_m", "lookahead_m"},
      "Look-ahead distance of the combined angle", "m", open_closed(0, 100), W::always,
      [](auto& c) -> auto& { return c.angle.lookahead_m; }));
  // The reward.
  visit(kind<RewardKind>(
      {"reward", "--reward", "reward", "reward", "reward"},
      "centred-bin: -|centre - new bin| (the seed's); combined-angle: -|angle| "
      "/ the reward scale",
      [](auto& c) -> auto& { return c.reward; }));
  visit(number(
      {"reward_scale_deg", "--reward-scale-deg", "reward_scale_deg", "reward_scale_deg",
       "reward_scale_deg"},
      "Combined-angle reward scale", "deg", open_closed(0, 180), W::combined_angle,
      [](auto& c) -> auto& { return c.reward_scale_deg; }));
  // The recovery guard. Off, the file's recovery_steps record says "off" and the JSON's
  // "recovery" false; qrecover-sim turns it off with --no-recovery (a flag without a value).
  visit(boolean(
      {"guard.enabled", nullptr, "recovery_enabled", nullptr, nullptr}, "The recovery guard on",
      [](auto& c) -> auto& { return c.guard.enabled; }));
  visit(count(
      {"guard.max_extreme_steps", "--recovery-steps", "recovery_steps", "recovery_steps",
       "recovery"},
      "Recovery guard: steer back after this many consecutive steps in an extreme bin",
      closed(0, 1000000), W::recovery, [](auto& c) -> auto& { return c.guard.max_extreme_steps; },
      /*off_when_inactive=*/true));
  // The lane (robot/lane_shield.hpp): where the robot may be while the learner drives.
  visit(number(
      {"lane.half_width_m", "--lane-half-width-m", "lane_half_width_m", "lane_half_width_m",
       "lane_half_width_m"},
      "While the learner drives, |cross-track| stays within this: a command the recovery could "
      "not bring back inside is replaced (0: no lane)",
      "m", closed(0, 100), W::always, [](auto& c) -> auto& { return c.lane.half_width_m; }));
  visit(boolean(
      {"lane.learn_refusals", "--lane-learn-refusals", "lane_learn_refusals", "lane_learn_refusals",
       "lane_learn_refusals"},
      "true: while training, an action the lane refused is learnt as one that leaves the lane",
      W::lane, [](auto& c) -> auto& { return c.lane.learn_refusals; }));
  visit(kind<StateKind>(
      {"state", "--state", "state", "state", "state"},
      "angle: the combined-angle bin (the seed's); angle-previous-action: the "
      "bin crossed with the action commanded before",
      [](auto& c) -> auto& { return c.state; }));
  // Latency and the base's acceleration limits: the robot's (Default::robot).
  visit(from_robot(number(
      {"latency_s", "--known-latency-s", "latency_s", "latency_s", "latency_s"},
      "The latency the learner is told, as a step test on the robot would measure it", "s",
      closed(0, 10), W::always, [](auto& c) -> auto& { return c.latency_s; })));
  visit(boolean(
      {"predict_state", "--predict-state", "predict_state", "predict_state", "predict_state"},
      "true: bin the angle of the pose predicted through the commands in flight "
      "(nominal kinematics)",
      [](auto& c) -> auto& { return c.predict_state; }));
  visit(boolean(
      {"delay_reward", "--delay-reward", "delay_reward", "delay_reward", "delay_reward"},
      "true: reward a decision with the measurement taken once its command has acted",
      [](auto& c) -> auto& { return c.delay_reward; }));
  visit(from_robot(number(
      {"linear_accel_m_s2", "--known-linear-accel-m-s2", "linear_accel_m_s2", "linear_accel_m_s2",
       "acceleration/linear_m_s2"},
      "The base's forward acceleration limit the learner is told, as its controller is "
      "configured: the prediction follows the ramp (0: none known)",
      "m/s^2", closed(0, 1000), W::acceleration,
      [](auto& c) -> auto& { return c.linear_accel_m_s2; })));
  visit(from_robot(number(
      {"angular_accel_deg_s2", "--known-angular-accel-deg-s2", "angular_accel_deg_s2",
       "angular_accel_deg_s2", "acceleration/angular_deg_s2"},
      "The base's turn-rate acceleration limit the learner is told (the Magni's 5 rad/s^2 "
      "is 286.5 deg/s^2; 0: none known)",
      "deg/s^2", closed(0, 100000), W::acceleration,
      [](auto& c) -> auto& { return c.angular_accel_deg_s2; })));
  // Convergence.
  visit(boolean(
      {"exploit_tried_only", "--exploit-tried-only", "exploit_tried_only", "exploit_tried_only",
       "exploit_tried_only"},
      "true: greedy choices pick among the actions already tried in the state",
      [](auto& c) -> auto& { return c.exploit_tried_only; }));
  visit(count(
      {"convergence.greedy_after_passes", "--greedy-after-passes", "greedy_after_passes",
       "greedy_after_passes", "greedy_after_passes"},
      "After this many passing evaluations in a row, train greedily until one fails (0: "
      "always explore)",
      closed(0, 1000000), W::always,
      [](auto& c) -> auto& { return c.convergence.greedy_after_passes; }));
  visit(boolean(
      {"convergence.restore_best", "--restore-best", "restore_best", "restore_best",
       "restore_best"},
      "true: when an evaluation fails, go back once to the table of the best passing "
      "evaluation",
      [](auto& c) -> auto& { return c.convergence.restore_best; }));
  // Finer tracking: the learned trim.
  visit(number(
      {"trim_gain", "--trim-gain", "trim_gain", "trim_gain", "trim/gain"},
      "Learned trim added to every turn rate: it moves by this many deg/s per second per "
      "metre of cross-track near the line (0: no trim)",
      "", closed(0, 100000), W::trim, [](auto& c) -> auto& { return c.trim_gain; }));
  visit(number(
      {"trim_window_deg", "--trim-window-deg", "trim_window_deg", "trim_window_deg",
       "trim/window_deg"},
      "The trim moves only while |combined angle| is below this", "deg", open_closed(0, 180),
      W::trim, [](auto& c) -> auto& { return c.trim_window_deg; }));
  visit(number(
      {"trim_limit_deg_s", "--trim-limit-deg-s", "trim_limit_deg_s", "trim_limit_deg_s",
       "trim/limit_deg_s"},
      "The trim stays within +- this", "deg/s", closed(0, 1000), W::trim,
      [](auto& c) -> auto& { return c.trim_limit_deg_s; }));
  // Re-adaptation when the damage changes.
  visit(kind<ChangeSignal>(
      {"adaptation.signal", "--detect-change", "detect_change", "change_signal", "change_signal"},
      "Re-adaptation: what the damage-change detector watches (td-error: "
      "|TD error| of learnt steps; tracking: |cross-track|; off)",
      [](auto& c) -> auto& { return c.adaptation.signal; }));
  visit(count(
      {"adaptation.window_steps", "--change-window-steps", "change_window_steps",
       "change_window_steps", "change_window_steps"},
      "Re-adaptation: learnt steps in the detector's window",
      closed(1, static_cast<double>(max_change_window_steps)), W::change_detection,
      [](auto& c) -> auto& { return c.adaptation.window_steps; }));
  visit(number(
      {"adaptation.threshold", "--change-threshold", "change_threshold", "change_threshold",
       "change_threshold"},
      "Re-adaptation: a change when the window mean exceeds this times the lowest "
      "window mean since learning (re-)started",
      "", open_closed(1, 1e6), W::change_detection,
      [](auto& c) -> auto& { return c.adaptation.threshold; }));
  visit(number(
      {"adaptation.keep_visits", "--reopen-keep-visits", "reopen_keep_visits", "reopen_keep_visits",
       "reopen_keep_visits"},
      "Re-adaptation: on a detected change every visit count is scaled by this (0: "
      "forgotten, 1: kept, exploring resumes)",
      "", closed(0, 1), W::change_detection,
      [](auto& c) -> auto& { return c.adaptation.keep_visits; }));
  visit(number(
      {"adaptation.keep_values", "--reopen-keep-values", "reopen_keep_values", "reopen_keep_values",
       "reopen_keep_values"},
      "Re-adaptation: on a detected change every value moves toward the initial value, "
      "keeping this fraction of the difference",
      "", closed(0, 1), W::change_detection,
      [](auto& c) -> auto& { return c.adaptation.keep_values; }));
}

/// A rule between two number fields: `lower` must not exceed `upper` (keys of FieldNames).
struct FieldOrder {
  const char* lower;
  const char* upper;
};
inline constexpr FieldOrder learner_field_orders[] = {{"decay_rate.end", "decay_rate.start"},
                                                      {"epsilon.min", "epsilon.start"}};

/// The names of the field with `key`; throws std::logic_error when no field has it.
inline FieldNames learner_field_names(std::string_view key) {
  std::optional<FieldNames> found;
  for_each_learner_field([&](const auto& f) {
    if (key == f.name.key) {
      found = f.name;
    }
  });
  if (!found) {
    throw std::logic_error(fmt::format("no learner field {}", key));
  }
  return *found;
}

/// The value of the number field with `key` in `c`.
template <class Config>
double learner_field_number(const Config& c, std::string_view key) {
  std::optional<double> found;
  for_each_learner_field([&](const auto& f) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(f)>::value_type, double>) {
      if (key == f.name.key) {
        found = f.of(c);
      }
    }
  });
  if (!found) {
    throw std::logic_error(fmt::format("no number field {}", key));
  }
  return *found;
}

/// What is wrong with a list for a field's bounds and order: the item (0-based) and the rule it
/// breaks (without the value: each consumer names it its way); nullopt when nothing is.
struct ListProblem {
  std::size_t index;
  std::string rule;
};
inline std::optional<ListProblem> find_list_problem(const std::vector<double>& values,
                                                    const Bounds& item, ListOrder order) {
  if (values.empty()) {
    return ListProblem{0, "needs at least one item"};
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!item.contains(values[i])) {
      return ListProblem{i, fmt::format("must be a finite number in {}", item.text())};
    }
    if (order == ListOrder::increasing && i > 0 && !(values[i] > values[i - 1])) {
      return ListProblem{i, fmt::format("must be greater than the item before ({}): values must "
                                        "be strictly increasing",
                                        values[i - 1])};
    }
    for (std::size_t j = 0; order == ListOrder::distinct && j < i; ++j) {
      if (values[i] == values[j]) {
        return ListProblem{i, fmt::format("repeats item {}: every value must differ", j + 1)};
      }
    }
  }
  return std::nullopt;
}

namespace detail {
/// Throws InvalidParameter naming LearnerConfig.<key> (and the item of a list) and the value
/// unless `v` keeps to the field's bounds and order. Flags and kinds have nothing to check.
template <class F, class T>
void require_field(const F& f, const T& v) {
  const std::string name = std::string("LearnerConfig.") + f.name.key;
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::size_t>) {
    require_parameter(f.bounds.contains(static_cast<double>(v)), name, v,
                      "must be in " + f.bounds.text());
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    if (const std::optional<ListProblem> p = find_list_problem(v, f.bounds, f.order)) {
      require_parameter(!v.empty(), name + ".size()", v.size(), p->rule);
      throw_invalid_parameter(fmt::format("{}[{}]", name, p->index), v[p->index], p->rule);
    }
  }
}
}  // namespace detail

}  // namespace qrecover
