// The simulated world an experiment runs in, in the units people use, how it becomes the
// simulator's parameters, and the one table of its fields: each field's member, qrecover-sim
// flag, fake Magni ROS parameter, experiment JSON key, help, unit and bounds. qrecover-sim's
// flags, the experiment JSON's "scenario" block, the summary line and the fake Magni's
// parameters all walk it, so a new damage is one member, one line in damage() and one table
// line here (and its launch argument, which roslaunch XML cannot loop over:
// tests/ros/launch_args_test.py checks it).
#pragma once

#include "qrecover_sim/localization.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/learner_fields.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/random.hpp"
#include "qrecover/training/episode_record.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

namespace qrecover::sim {

/// The most control steps an episode may take (--max-steps, and the length / (speed x period)
/// of an episode).
inline constexpr std::size_t max_steps_per_episode = 10000000;

struct Scenario {
  double bias_deg_s = -10.0;  ///< the seed's handicap
  double motor_ratio = 1.0;
  double wheel_radius_scale = 1.0;
  double odom_yaw_drift_deg_per_m = 0.0;
  std::size_t latency_steps = 0;  ///< whole control periods of latency (--latency-steps)
  double latency_s =
      0.0;  ///< latency in seconds (--latency-s; qrecover-sim sets it from latency_steps too)
  double turn_noise_deg_s = 0.0;
  double pose_noise_m = 0.0;
  bool magni_limits = false;
  double speed_m_s = 0.2;
  double period_s = 0.2;
  double episode_length_m = 4.0;
  bool random_start = false;
  bool shuttle = false;  ///< reset-free: legs back and forth on the line, turns between (--shuttle)
  double start_y_max_m = 0.10;                   ///< random start: |y| up to this
  double start_yaw_max_deg = 10.0;               ///< random start: |yaw| up to this
  std::optional<std::size_t> change_at_episode;  ///< training episodes before the change
  double bias_after_deg_s = 0.0;   ///< the bias after the change (the bias when not given)
  double motor_ratio_after = 1.0;  ///< the motor ratio after the change (the ratio when not given)
  double pass_tolerance_m = 0.05;
  double pass_window_m = 3.0;
  std::size_t max_steps = 0;  ///< 0: three times the steps the episode length needs
  /// Localization (docs/localization.md): fixes of the true pose at this rate; 0: none, the
  /// learner sees the odometry.
  double localization_hz = 0.0;
  double localization_noise_m = 0.02;
  double localization_yaw_noise_deg = 1.0;
  double localization_latency_s = 0.2;
  double localization_blend_s = 1.0;  ///< the fusion's blend time constant (0: the naive jump)
  /// --route: a route name or file (route_drive.hpp); "line", the default, is today's
  /// StraightLine through the start.
  std::string route = "line";
  std::size_t laps = 1;  ///< --laps: the laps of a closed route an evaluation drives
  /// Whether the route closes (set where the route is read): an open one's episode is the route
  /// driven once, not a lap.
  bool route_closed = true;

  bool drives_route() const noexcept { return route != "line"; }

  /// Decision cap per episode.
  std::size_t step_cap() const {
    if (max_steps > 0) {
      return max_steps;
    }
    return default_step_cap(episode_length_m, speed_m_s, period_s);
  }

  EpisodeSettings episode_settings(bool record_steps) const {
    EpisodeSettings e;
    e.episode_length_m = episode_length_m;
    e.max_steps = step_cap();
    e.pass.tolerance_m = pass_tolerance_m;
    e.pass.window_m = pass_window_m;
    e.record_steps = record_steps;
    e.control_period_s = period_s;
    return e;
  }

  /// The damage for a summary line: "bias -10 deg/s, latency 0.2 s, motor ratio 0.9, ...".
  std::string damage_summary() const;

  /// What the runs count: a shuttle's legs, a closed route's laps, or episodes.
  const char* unit() const noexcept {
    return shuttle ? "legs" : drives_route() && route_closed ? "laps" : "episodes";
  }

  /// The simulated base's acceleration limits (none without --magni-limits).
  AccelerationLimits acceleration() const noexcept {
    DiffDriveParams robot;
    robot.acceleration_limits = magni_limits;
    return robot.acceleration();
  }

  /// How late commands act (s): latency_s, or latency_steps whole periods.
  double latency() const noexcept {
    return latency_steps > 0 ? static_cast<double>(latency_steps) * period_s : latency_s;
  }

  DamageParams damage(double bias, double ratio) const {
    DamageParams d;
    d.bias_rad_s = deg_to_rad(bias);
    d.motor_ratio = ratio;
    d.wheel_radius_scale = wheel_radius_scale;
    d.odom_yaw_drift_rad_per_m = deg_to_rad(odom_yaw_drift_deg_per_m);
    d.latency_s = latency();
    d.turn_noise_rad_s = deg_to_rad(turn_noise_deg_s);
    d.pose_noise_m = pose_noise_m;
    return d;
  }
  DamageParams damage_before() const { return damage(bias_deg_s, motor_ratio); }
  DamageParams damage_after() const { return damage(bias_after_deg_s, motor_ratio_after); }

  /// Sets what the scenario says of the robot, its damage and its start bounds in `p` (the
  /// simulator's run and the fake Magni alike); the period, start pose and seed stay.
  void apply_to(SimParams& p) const {
    p.robot.acceleration_limits = magni_limits;
    p.damage = damage_before();
    p.random_start = random_start;
    p.start_bounds.lateral_m = start_y_max_m;
    p.start_bounds.yaw_rad = deg_to_rad(start_yaw_max_deg);
  }

  /// The simulator for one run; `final_damage` starts it with the damage after the change.
  SimParams sim_params(std::uint64_t seed, bool final_damage = false) const {
    SimParams p;
    apply_to(p);
    if (final_damage && change_at_episode) {
      p.damage = damage_after();
    }
    if (change_at_episode && !final_damage) {
      p.change = DamageChange{*change_at_episode, damage_after()};
    }
    p.period_s = period_s;
    p.start = Pose2D{0.0, 0.0, 0.0};
    p.seed = seed;
    p.validate();
    return p;
  }

  bool localized() const noexcept { return localization_hz > 0.0; }
  LocalizationParams localization() const noexcept {
    return {localization_hz, localization_noise_m, deg_to_rad(localization_yaw_noise_deg),
            localization_latency_s};
  }
  FusionParams fusion() const noexcept {
    FusionParams f;
    f.period_s = period_s;
    f.blend_time_s = localization_blend_s;
    return f;
  }

  /// The path every run drives: the line through the nominal start along its heading.
  static StraightLine path() { return StraightLine({0.0, 0.0}, 0.0); }
};

/// A field's names, one per consumer; nullptr: that consumer does not have it (or, said where,
/// writes it its own way).
struct ScenarioFieldNames {
  const char* key;    ///< the member of Scenario
  const char* flag;   ///< qrecover-sim's flag
  const char* param;  ///< the fake Magni's private parameter (~param)
  const char* json;   ///< the key in the experiment JSON's "scenario" block
};

/// When the JSON's "scenario" block holds a field.
enum class Echo {
  always,
  when_set,           ///< a flag that is on (the JSON of runs without it stays as it was)
  with_random_start,  ///< random_start on
  with_change,        ///< a damage change scheduled
  with_localization,  ///< localization on (localization_hz > 0)
};

/// When the summary line names a field: never, always, or when it is not the default's value
/// (a healthy robot, but for the bias).
enum class Summary { none, always, when_set };

/// One field of Scenario: T its type (double, std::size_t or bool).
template <class T, class Access>
struct ScenarioField : FieldDescription<T, Access> {
  ScenarioFieldNames name;
  bool damage;  ///< a damage (qrecover-sim's help group), or the robot and episode
  Echo echo;
  Summary summary;
  const char* summary_text;  ///< the summary's words, "{}" the value
  const char* before;  ///< damage after a change: the key of the field it replaces (its default)
};

namespace scenario_fields {
template <class Access>
constexpr ScenarioField<double, Access> number(ScenarioFieldNames n, const char* help,
                                               const char* unit, Bounds b, bool damage, Access a) {
  return {{help, unit, b, a}, n, damage, Echo::always, Summary::none, nullptr, nullptr};
}
/// A damage named in the summary line as `text` (when_set: unless it is the healthy value).
template <class Access>
constexpr ScenarioField<double, Access> damage(ScenarioFieldNames n, const char* help,
                                               const char* unit, Bounds b, const char* text,
                                               Access a, Summary when = Summary::when_set) {
  return {{help, unit, b, a}, n, true, Echo::always, when, text, nullptr};
}
/// The damage after a change, `before` the key of the field it replaces.
template <class Access>
constexpr ScenarioField<double, Access> after_change(ScenarioFieldNames n, const char* help,
                                                     const char* unit, Bounds b, const char* before,
                                                     Access a) {
  return {{help, unit, b, a}, n, true, Echo::with_change, Summary::none, nullptr, before};
}
template <class Access>
constexpr ScenarioField<std::size_t, Access> count(ScenarioFieldNames n, const char* help, Bounds b,
                                                   bool damage, Access a) {
  return {{help, "", b, a}, n, damage, Echo::always, Summary::none, nullptr, nullptr};
}
template <class Access>
constexpr ScenarioField<bool, Access> flag(ScenarioFieldNames n, const char* help, Echo echo,
                                           const char* summary_text, Access a) {
  return {{help, "", Bounds{}, a},
          n,
          false,
          echo,
          summary_text != nullptr ? Summary::when_set : Summary::none,
          summary_text,
          nullptr};
}
/// A field of the localization: in the JSON when it is on; `text`: the summary's words then.
template <class Access>
constexpr ScenarioField<double, Access> localization(ScenarioFieldNames n, const char* help,
                                                     const char* unit, Bounds b, const char* text,
                                                     Access a) {
  return {{help, unit, b, a},
          n,
          false,
          Echo::with_localization,
          text != nullptr ? Summary::when_set : Summary::none,
          text,
          nullptr};
}
template <class Access>
constexpr ScenarioField<double, Access> start_bound(ScenarioFieldNames n, const char* help,
                                                    const char* unit, Bounds b, Access a) {
  return {{help, unit, b, a}, n, false, Echo::with_random_start, Summary::none, nullptr, nullptr};
}
}  // namespace scenario_fields

/// Calls `visit(field)` for every field of Scenario, in the order of qrecover-sim's help and
/// the summary line. Not in the table: change_at_episode (qrecover-sim's --change-at-episode;
/// the fake Magni changes its damage after ~change_after_m metres instead) and the JSON's
/// max_steps (the step cap, scenario_json).
template <class Visit>
void for_each_scenario_field(Visit&& visit) {
  using namespace scenario_fields;
  // The damage. Bounds: what the model runs exactly and a learner can be told (latency).
  visit(damage(
      {"bias_deg_s", "--bias-deg-s", "bias_deg_s", "bias_deg_s"},
      "Constant turn-rate bias added to every command, the seed's handicap", "deg/s",
      closed(-360, 360), "bias {} deg/s", [](auto& s) -> auto& { return s.bias_deg_s; },
      Summary::always));
  visit(count(
      {"latency_steps", "--latency-steps", nullptr, "latency_steps"},
      "Commands act this many control periods late",
      closed(0, static_cast<double>(SimParams::max_latency_periods)), true,
      [](auto& s) -> auto& { return s.latency_steps; }));
  visit(damage(
      {"latency_s", "--latency-s", "latency_s", "latency_s"},
      "Commands act this many seconds late (any value: a command can change mid-period)", "s",
      closed(0, DamageParams::max_latency_s), "latency {} s",
      [](auto& s) -> auto& { return s.latency_s; }));
  visit(damage(
      {"motor_ratio", "--motor-ratio", "motor_ratio", "motor_ratio"},
      "Right wheel turns at this ratio of its command (1 = healthy)", "", open_closed(0, 10),
      "motor ratio {}", [](auto& s) -> auto& { return s.motor_ratio; }));
  visit(damage(
      {"wheel_radius_scale", "--wheel-radius-scale", "wheel_radius_scale", "wheel_radius_scale"},
      "Right wheel's true radius / nominal (flat tyre; odometry does not see it)", "",
      open_closed(0, 10), "wheel radius x{}",
      [](auto& s) -> auto& { return s.wheel_radius_scale; }));
  visit(damage(
      {"odom_yaw_drift_deg_per_m", "--odom-yaw-drift-deg-per-m", "odom_yaw_drift_deg_per_m",
       "odom_yaw_drift_deg_per_m"},
      "Reported yaw drifts from the truth by this much per metre driven", "deg/m",
      closed(-360, 360), "odometry drift {} deg/m",
      [](auto& s) -> auto& { return s.odom_yaw_drift_deg_per_m; }));
  visit(damage(
      {"turn_noise_deg_s", "--turn-noise-deg-s", "turn_noise_deg_s", "turn_noise_deg_s"},
      "Standard deviation of Gaussian noise on the executed turn rate", "deg/s", closed(0, 360),
      "turn noise {} deg/s", [](auto& s) -> auto& { return s.turn_noise_deg_s; }));
  visit(damage(
      {"pose_noise_m", "--pose-noise-m", "pose_noise_m", "pose_noise_m"},
      "Standard deviation of Gaussian noise on the reported x and y", "m", closed(0, 10),
      "pose noise {} m", [](auto& s) -> auto& { return s.pose_noise_m; }));
  visit(flag(
      {"magni_limits", "--magni-limits", "acceleration_limits", "magni_limits"},
      "Acceleration limits of the Magni on (1.1 m/s^2, 5 rad/s^2)", Echo::always,
      "Magni acceleration limits", [](auto& s) -> auto& { return s.magni_limits; }));
  // A damage change (qrecover-sim: after --change-at-episode; the fake: after ~change_after_m).
  visit(after_change(
      {"bias_after_deg_s", "--bias-after-deg-s", "bias_after_deg_s", "bias_after_deg_s"},
      "Turn-rate bias after the damage change", "deg/s", closed(-360, 360), "bias_deg_s",
      [](auto& s) -> auto& { return s.bias_after_deg_s; }));
  visit(after_change(
      {"motor_ratio_after", "--motor-ratio-after", "motor_ratio_after", "motor_ratio_after"},
      "Motor ratio after the damage change", "", open_closed(0, 10), "motor_ratio",
      [](auto& s) -> auto& { return s.motor_ratio_after; }));
  // The robot and the episode (the fake Magni: its start; the learner node has the rest).
  visit(number(
      {"speed_m_s", "--speed", nullptr, "speed_m_s"}, "Forward speed", "m/s", open_closed(0, 1),
      false, [](auto& s) -> auto& { return s.speed_m_s; }));
  visit(number(
      {"period_s", "--period", nullptr, "period_s"}, "Control period", "s",
      closed(SimParams::min_period_s, 10), false, [](auto& s) -> auto& { return s.period_s; }));
  visit(number(
      {"episode_length_m", "--episode-length", nullptr, "episode_length_m"},
      "Path length of an episode", "m", open_closed(0, 1000), false,
      [](auto& s) -> auto& { return s.episode_length_m; }));
  visit(count(
      {"max_steps", "--max-steps", nullptr, nullptr},
      "Decisions before an episode is cut (0: three times the nominal steps)",
      closed(0, static_cast<double>(max_steps_per_episode)), false,
      [](auto& s) -> auto& { return s.max_steps; }));
  visit(flag(
      {"random_start", "--random-start", "random_start", "random_start"},
      "Start each episode at a random offset and heading within the start bounds", Echo::always,
      nullptr, [](auto& s) -> auto& { return s.random_start; }));
  visit(flag(
      {"shuttle", "--shuttle", nullptr, "shuttle"},
      "Reset-free: after each leg (evaluations too) turn on the spot with the damage "
      "acting and drive the same line back; counts legs",
      Echo::when_set, nullptr, [](auto& s) -> auto& { return s.shuttle; }));
  visit(start_bound(
      {"start_y_max_m", "--start-y-max-m", "start_lateral_m", "start_y_max_m"},
      "Random start: largest |offset|", "m", closed(0, 10),
      [](auto& s) -> auto& { return s.start_y_max_m; }));
  visit(start_bound(
      {"start_yaw_max_deg", "--start-yaw-max-deg", "start_yaw_spread_deg", "start_yaw_max_deg"},
      "Random start: largest |heading offset|", "deg", closed(0, 180),
      [](auto& s) -> auto& { return s.start_yaw_max_deg; }));
  visit(number(
      {"pass_tolerance_m", "--pass-tolerance-m", nullptr, "pass_tolerance_m"},
      "An evaluation passes when |cross-track| stays below this over the window", "m",
      open_closed(0, 10), false, [](auto& s) -> auto& { return s.pass_tolerance_m; }));
  visit(number(
      {"pass_window_m", "--pass-window-m", nullptr, "pass_window_m"},
      "The pass window: the last this many metres of the episode", "m", open_closed(0, 1000), false,
      [](auto& s) -> auto& { return s.pass_window_m; }));
  // Localization: fixes of the true pose fused with the odometry. The fake Magni publishes them
  // as map -> odom; the blend is the learner's (its ~localization_blend_s).
  visit(localization(
      {"localization_hz", "--localization-hz", "localization_hz", "localization_hz"},
      "Localization: fixes of the true pose at this rate, fused with the odometry (0: none; at "
      "most one a control period)",
      "Hz", closed(0, 1000), "localization {} Hz",
      [](auto& s) -> auto& { return s.localization_hz; }));
  visit(localization(
      {"localization_noise_m", "--localization-noise-m", "localization_noise_m",
       "localization_noise_m"},
      "Localization: standard deviation of a fix's x and y", "m", closed(0, 10), nullptr,
      [](auto& s) -> auto& { return s.localization_noise_m; }));
  visit(localization(
      {"localization_yaw_noise_deg", "--localization-yaw-noise-deg", "localization_yaw_noise_deg",
       "localization_yaw_noise_deg"},
      "Localization: standard deviation of a fix's yaw", "deg", closed(0, 180), nullptr,
      [](auto& s) -> auto& { return s.localization_yaw_noise_deg; }));
  visit(localization(
      {"localization_latency_s", "--localization-latency-s", "localization_latency_s",
       "localization_latency_s"},
      "Localization: a fix arrives this long after it was taken", "s", closed(0, 10), nullptr,
      [](auto& s) -> auto& { return s.localization_latency_s; }));
  visit(localization(
      {"localization_blend_s", "--localization-blend-s", nullptr, "localization_blend_s"},
      "Localization: time constant over which a fix's correction is blended in (0: at once, "
      "the naive jump)",
      "s", closed(0, 100), nullptr, [](auto& s) -> auto& { return s.localization_blend_s; }));
}

/// The names and bounds of the field with `key`; throws std::logic_error when no field has it.
struct ScenarioFieldInfo {
  ScenarioFieldNames name;
  Bounds bounds;
};
inline ScenarioFieldInfo scenario_field(std::string_view key) {
  std::optional<ScenarioFieldInfo> found;
  for_each_scenario_field([&](const auto& f) {
    if (key == f.name.key) {
      found = ScenarioFieldInfo{f.name, f.bounds};
    }
  });
  if (!found) {
    throw std::logic_error(fmt::format("no scenario field {}", key));
  }
  return *found;
}

/// A localization field given without localization_hz above 0 fails: `given(f)` says whether
/// field f was given, `name(f.name)` is how the caller names it, `fail(name, rule)` throws.
template <class Given, class Name, class Fail>
void check_localization_given(const Scenario& s, Given&& given, Name&& name, Fail&& fail) {
  if (s.localized()) {
    return;
  }
  const std::string hz = name(scenario_field("localization_hz").name);
  for_each_scenario_field([&](const auto& f) {
    if (f.echo == Echo::with_localization && given(f) &&
        std::string_view(f.name.key) != "localization_hz") {
      fail(name(f.name), fmt::format("needs {} above 0", hz));
    }
  });
}

/// The rules between the localization's flags and the rest: a localization flag needs
/// --localization-hz, the latency must fit the fusion's history, and the shuttle has none yet.
/// `given(f)` says whether field f was given, `fail(flag, rule)` throws.
template <class Given, class Fail>
void check_localization(const Scenario& s, Given&& given, Fail&& fail) {
  check_localization_given(
      s, given, [](const ScenarioFieldNames& n) { return std::string(n.flag); }, fail);
  if (!s.localized()) {
    return;
  }
  if (s.shuttle) {
    fail("--localization-hz", "is not available with --shuttle yet");
  }
  const double most = PoseFusion<>(s.fusion()).max_latency_s();
  if (s.localization_latency_s > most) {
    fail("--localization-latency-s",
         fmt::format("{} s is more than the fusion keeps: {} control periods of --period {} s "
                     "({} s)",
                     s.localization_latency_s, PoseFusion<>::capacity - 1, s.period_s, most));
  }
}

/// The number field with `key` of `s`; throws std::logic_error when no number field has it.
template <class S>
auto& scenario_number(S& s, std::string_view key) {
  decltype(&s.bias_deg_s) found = nullptr;
  for_each_scenario_field([&](const auto& f) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(f)>::value_type, double>) {
      if (key == f.name.key) {
        found = &f.of(s);
      }
    }
  });
  if (found == nullptr) {
    throw std::logic_error(fmt::format("no scenario number field {}", key));
  }
  return *found;
}

/// Every damage after a change not given (`given(f)` false) takes the value it replaces.
template <class Given>
void complete_change(Scenario& s, Given&& given) {
  for_each_scenario_field([&](const auto& f) {
    if constexpr (std::is_same_v<typename std::decay_t<decltype(f)>::value_type, double>) {
      if (f.before != nullptr && !given(f)) {
        f.of(s) = scenario_number(s, f.before);
      }
    }
  });
}

/// The names `pick` gives of the damage-after-change fields, as "a or b" (an error's words).
template <class Pick>
std::string after_change_names(Pick&& pick) {
  std::string out;
  for_each_scenario_field([&](const auto& f) {
    if (f.before != nullptr) {
      out += (out.empty() ? "" : " or ") + std::string(pick(f.name));
    }
  });
  return out;
}

/// The rule of a damage change: its trigger (`trigger` given, named `trigger_name`) needs a
/// damage after it, and a damage after it needs the trigger. `given(f)` says whether field f was
/// given, `pick` names a field, `fail(name, rule)` throws.
template <class Given, class Pick, class Fail>
void check_change(bool trigger, const std::string& trigger_name, Given&& given, Pick&& pick,
                  Fail&& fail) {
  bool after = false;
  for_each_scenario_field([&](const auto& f) {
    if (f.before != nullptr && given(f)) {
      after = true;
      if (!trigger) {
        fail(std::string(pick(f.name)), "needs " + trigger_name);
      }
    }
  });
  if (trigger && !after) {
    fail(trigger_name, "needs " + after_change_names(pick));
  }
}

inline std::string Scenario::damage_summary() const {
  const Scenario healthy;
  std::string out;
  for_each_scenario_field([&](const auto& f) {
    if (f.summary == Summary::always ||
        (f.summary == Summary::when_set && f.of(*this) != f.of(healthy))) {
      out += (out.empty() ? "" : ", ") + fmt::format(fmt::runtime(f.summary_text), f.of(*this));
    }
  });
  return out;
}

/// Seed of stream `stream` of run `index` under base seed `base`: a pure function, so results
/// never depend on which thread ran which run. Run 0 of an experiment with --seed S uses the
/// same seeds as `train --seed S`.
inline std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index, std::uint64_t stream) {
  std::uint64_t state = base;
  std::uint64_t h = splitmix64(state);
  state = h ^ (index * 0xD1B54A32D192ED03ULL);
  h = splitmix64(state);
  state = h ^ (stream * 0x8CB92BA72F3D8DD7ULL);
  return splitmix64(state);
}

inline constexpr std::uint64_t robot_stream = 1;
inline constexpr std::uint64_t learner_stream = 2;
inline constexpr std::uint64_t localization_stream = 3;

/// Calls fn(io) with what a learner (or the PI baseline) drives: the robot itself, or with
/// localization the robot seen through its odometry corrected by its fixes (`seed` seeds them).
template <class Fn>
decltype(auto) with_pose_source(SimRobot& robot, const Scenario& s, std::uint64_t seed, Fn&& fn) {
  if (!s.localized()) {
    return fn(robot);
  }
  LocalizedSimRobot localized(robot, s.localization(), s.fusion(), seed);
  return fn(localized);
}

}  // namespace qrecover::sim
