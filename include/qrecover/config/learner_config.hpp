// A learner described at run time: everything that defines it, in the units people use
// (degrees, deg/s, metres). The named ones are in qrecover/config/presets.hpp; with_trainer
// (qrecover/config/with_trainer.hpp) turns a description into a compile-time Trainer type; the
// fields' names, ranges and help for every consumer are in qrecover/config/learner_fields.hpp.
#pragma once

#include "qrecover/action/command_trim.hpp"
#include "qrecover/config/kinds.hpp"
#include "qrecover/config/learner_fields.hpp"
#include "qrecover/error.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/robot/velocity_ramp.hpp"
#include "qrecover/training/trainer_params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace qrecover {

/// Everything that defines a learner. Units at the edges: degrees, deg/s, metres, m/s. The
/// defaults are the seed report's state, actions and episode; the learning fields default to
/// its basic learner (presets::basic()). The settings the trainer takes as they are (the
/// look-ahead, gamma, the guard, convergence, adaptation, latency handling, initial values) are
/// the LearnerSettings base, in the trainer's own struct and units.
struct LearnerConfig : LearnerSettings {
  /// The seed's basic learner handles no latency.
  LearnerConfig() noexcept {
    predict_state = false;
    delay_reward = false;
  }

  /// Written into table files and refused on resume when it differs.
  std::string name = "custom";
  /// latency_s is the robot's (measured, or 0 for one that acts at once), not a default left
  /// alone: presets::best(latency_s), the tools and a learner file set it. Not a record of the
  /// file: it gates building a trainer (require_latency_told), not what is learnt.
  bool latency_told = false;
  /// Combined-angle bin edges (deg, strictly increasing): n edges give n + 1 states. The seed's
  /// ten bins: below -20, 5-degree bins from -20 to 20, above 20.
  std::vector<double> bin_edges_deg{-20, -15, -10, -5, 0, 5, 10, 15, 20};
  /// Turn rates to choose from (deg/s), each at speed_m_s.
  std::vector<double> actions_deg_s{-50, -25, -15, -5, 0, 5, 15, 25, 50};
  double speed_m_s = 0.2;  ///< forward speed of every action
  /// angle: the seed's, the bin alone; angle-previous-action: the bin crossed with the action
  /// commanded before (the exact Markov state under one period of latency, action_count times
  /// the table).
  StateKind state = StateKind::angle;
  /// The base's acceleration limits as its controller is configured (the simulator's Magni: 1.1
  /// m/s^2 and 5 rad/s^2 = 286.5 deg/s^2): the prediction then follows the ramp toward each
  /// command (TrainerParams::acceleration). 0: no limit known.
  double linear_accel_m_s2 = 0.0;
  double angular_accel_deg_s2 = 0.0;

  /// How training episodes choose: random (basic), least-visited (optimized), epsilon-greedy.
  ExplorerKind explorer = ExplorerKind::random;
  EpsilonSchedule epsilon{};         ///< used by epsilon-greedy only
  CountBonusExplorer count_bonus{};  ///< used by count-bonus; its bonus also by directed

  /// Which alpha schedule the update uses; only the matching *_rate field below is read.
  RateKind rate = RateKind::episode_decay;
  ConstantRate constant_rate{0.1};
  /// The seed's hand decay, as we fix it: 0.5 for the first two training episodes, then 0.1
  /// lower after every second one (0.5, 0.5, 0.4, 0.4, 0.3, 0.3, 0.2, 0.2, 0.1, ...). The
  /// report only says "decreased periodically until it reached 0.1"; every second episode
  /// matches its rhythm of one evaluation per two training runs.
  EpisodeDecayRate decay_rate{0.5, 0.1, 0.1, 2};
  /// alpha = max(alpha_min, 1 / (1 + n)^omega) for the n-th update of a pair.
  VisitCountRate visit_rate{1.0, 0.0};

  /// A learned trim added to every chosen turn rate (TrimParams): the trim moves by trim_gain
  /// deg/s per second per metre of cross-track while |combined angle| < trim_window_deg, and
  /// stays within +-trim_limit_deg_s. 0: no trim.
  double trim_gain = 0.0;
  double trim_window_deg = 20.0;
  double trim_limit_deg_s = 30.0;

  /// centred-bin: the seed's -|4.5 - new bin|; combined-angle: -|angle| / reward_scale_deg.
  RewardKind reward = RewardKind::centred_bin;
  double reward_scale_deg = 5.0;

  /// Throws InvalidParameter naming the field (LearnerConfig.<field>) and its value: the ranges
  /// of the table of fields (learner_fields.hpp), then each component's own rules (e.g. an
  /// alpha end above its start, an epsilon floor above its start: learner_field_orders).
  void validate() const {
    for_each_learner_field([this](const auto& f) { detail::require_field(f, f.of(*this)); });
    epsilon.validate();
    count_bonus.validate();
    adaptation.validate();
    constant_rate.validate();
    decay_rate.validate();
    visit_rate.validate();
    trim_params().validate();
  }

  /// The acceleration limits in the trainer's units; 0 is no limit.
  AccelerationLimits acceleration() const noexcept {
    constexpr double none = std::numeric_limits<double>::infinity();
    return AccelerationLimits{linear_accel_m_s2 > 0.0 ? linear_accel_m_s2 : none,
                              angular_accel_deg_s2 > 0.0 ? deg_to_rad(angular_accel_deg_s2) : none};
  }
  /// The reverse of acceleration(): a robot's limits (infinite: none) into the fields.
  void set_acceleration(const AccelerationLimits& limits) noexcept {
    linear_accel_m_s2 = std::isinf(limits.linear_m_s2) ? 0.0 : limits.linear_m_s2;
    angular_accel_deg_s2 =
        std::isinf(limits.angular_rad_s2) ? 0.0 : rad_to_deg(limits.angular_rad_s2);
  }

  /// The trim in the trainer's units (rad).
  TrimParams trim_params() const noexcept {
    return TrimParams{deg_to_rad(trim_gain), deg_to_rad(trim_window_deg),
                      deg_to_rad(trim_limit_deg_s)};
  }

  std::size_t angle_bin_count() const noexcept { return bin_edges_deg.size() + 1; }
  std::size_t state_count() const noexcept {
    return state == StateKind::angle ? angle_bin_count() : angle_bin_count() * action_count();
  }
  std::size_t action_count() const noexcept { return actions_deg_s.size(); }
};

/// Refuses a config that handles latency (predict_state, delay_reward) but was told none: it
/// would learn as if the robot acted at once, silently worse (docs/results.md). make_trainer
/// checks it, so every way of building a trainer from a config does.
inline void require_latency_told(const LearnerConfig& c) {
  require_parameter(
      c.latency_told || c.latency_s > 0.0 || !(c.predict_state || c.delay_reward),
      fmt::format("LearnerConfig.latency_s of config '{}'", c.name), c.latency_s,
      "it predicts through the robot's latency (predict_state, delay_reward) and must be told "
      "it: measure it (qrecover_latency_probe on a ROS robot, a step test otherwise) and set "
      "latency_s, e.g. presets::best(latency_s); for a robot that acts at once, turn "
      "predict_state and delay_reward off, or set latency_told");
}

}  // namespace qrecover
