// What a trainer is given: the episode, the learning update, the guard, the pass rule, the
// convergence and adaptation rules, latency handling and the trim (TrainerParams).
#pragma once

#include "qrecover/action/command_trim.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/learning/q_learner.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/robot/lane_shield.hpp"
#include "qrecover/robot/recovery_guard.hpp"
#include "qrecover/robot/velocity_ramp.hpp"
#include "qrecover/training/adaptation.hpp"
#include "qrecover/training/episode_record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace qrecover {

/// What the trainer does with its own greedy evaluations: a learner that has driven the path
/// should stop disturbing what it learnt, and go back to learning when it no longer drives it.
struct ConvergenceParams {
  /// After this many passing evaluations in a row, training episodes act greedily (they still
  /// learn) until an evaluation fails; 0: always explore.
  std::size_t greedy_after_passes = 0;
  /// Keep a copy of the table of the best passing evaluation (lowest RMS); when a later
  /// evaluation fails, go back to it, once: the copy is then dropped, so a robot whose damage
  /// changed learns on instead of returning to a stale table. One table copy per improvement.
  bool restore_best = false;
};

/// What an episode is, independent of the learner.
struct EpisodeSettings {
  double episode_length_m = 4.0;  ///< progress at which an episode terminates (the goal)
  std::size_t max_steps = 300;    ///< decisions before an episode is truncated
  PassCriterion pass{};           ///< when a greedy evaluation counts as driving the path
  bool record_steps = true;       ///< keep every step in EpisodeRecord::steps
  /// The robot's control period (s). With the actions' forward speed it tells whether
  /// max_steps can reach episode_length_m at all; a cap that cannot is refused up front.
  double control_period_s = 0.2;
};

/// A step cap that leaves an episode of `length_m` at `speed_m_s`, decided every `period_s`,
/// three times the decisions it needs (the simulator's and the ROS node's default).
inline std::size_t default_step_cap(double length_m, double speed_m_s, double period_s) {
  return static_cast<std::size_t>(3.0 * std::ceil(length_m / (speed_m_s * period_s)));
}

/// What a learner decides beyond its components, in the trainer's units. LearnerConfig holds it
/// as it is: a new setting is a member here (or in one of these structs) and one line in
/// config/learner_fields.hpp.
struct LearnerSettings {
  CombinedAngle angle{};
  QLearningParams learning{};
  RecoveryGuardParams guard{};
  ConvergenceParams convergence{};
  AdaptationParams adaptation{};  ///< detect a damage change and re-open learning
  /// The lane the robot keeps while the trainer drives (LaneShield); default: none.
  LaneParams lane{};
  /// Greedy choices (evaluation, act(), converged training) pick among the actions already
  /// tried in the state: an initial value is not knowledge (GreedyExplorer::tried_only).
  bool exploit_tried_only = false;
  /// Every Q value before learning (the table's visits start at 0 whatever it is).
  double initial_value = 0.0;
  /// How late the robot acts on a command (s), as a step test measures it. With latency the
  /// measured angle is not the one the next command acts on, and the next measurement does not
  /// show the command's effect yet: the angle alone is not Markov. The two switches below handle
  /// it; with latency_s = 0 both are no-ops. At most TrainerParams::max_predicted_periods
  /// control periods.
  double latency_s = 0.0;
  /// Bin the combined angle of the pose predicted through the commands still in flight, with
  /// nominal kinematics and no knowledge of the damage (model-based prediction, as a Smith
  /// predictor does): the table stays the size of the undelayed one.
  bool predict_state = true;
  /// Reward a decision with the measurement taken once its command has acted, ceil(latency_s /
  /// control_period_s) steps later, instead of with the next (predicted) state: the prediction
  /// does not know the damage, so rewarding it would learn to centre the prediction, not the
  /// robot. The update waits for that measurement; the last decisions of an episode, whose
  /// measurement never comes, learn nothing.
  bool delay_reward = true;
};

/// Everything a Trainer is given: the episode, the learner's settings, and what only the trainer
/// has (the seed, the stale-pose rule, the limits and the trim in its own units).
struct TrainerParams : EpisodeSettings, LearnerSettings {
  /// Consecutive ticks without a usable pose before the episode is aborted (robot stopped).
  std::size_t max_stale_ticks = 5;
  std::uint64_t seed = 0;  ///< seeds every random choice of the trainer
  /// The base's acceleration limits as a step test or its controller's configuration gives
  /// them: the prediction then follows the ramp toward each command (NominalBase). Default: none.
  AccelerationLimits acceleration{};
  /// A learned turn-rate trim added to every chosen action (CommandTrim); gain 0: none.
  TrimParams trim{};
  /// The longest latency, in control periods: the trainer keeps this many commands and one more.
  static constexpr std::size_t max_predicted_periods = 7;

  void validate() const {
    require_parameter(std::isfinite(episode_length_m) && episode_length_m > 0.0,
                      "TrainerParams.episode_length_m", episode_length_m, "must be > 0");
    require_parameter(max_steps >= 1, "TrainerParams.max_steps", max_steps, "must be >= 1");
    require_parameter(std::isfinite(control_period_s) && control_period_s > 0.0,
                      "TrainerParams.control_period_s", control_period_s, "must be > 0");
    require_parameter(std::isfinite(initial_value), "TrainerParams.initial_value", initial_value,
                      "must be finite");
    require_parameter(
        std::isfinite(latency_s) && latency_s >= 0.0 &&
            LatencySplit::of(latency_s, control_period_s).periods <= max_predicted_periods,
        "TrainerParams.latency_s", latency_s,
        fmt::format("must be >= 0 and at most {} control periods of {} s", max_predicted_periods,
                    control_period_s));
    angle.validate();
    acceleration.validate("TrainerParams.acceleration");
    trim.validate();
    learning.validate();
    guard.validate();
    pass.validate();
    adaptation.validate();
    lane.validate();
  }
};

/// Refuses a path along which an evaluation could pass without driving the pass window.
inline void require_path_fits(const TrainerParams& params, double path_length_m) {
  if (!(path_length_m >= params.pass.window_m)) {
    throw_invalid_parameter("path length", path_length_m,
                            fmt::format("must be at least the pass window PassCriterion.window_m "
                                        "= {} m",
                                        params.pass.window_m));
  }
}

/// Refuses a step cap that cannot reach the goal even driving straight at full speed.
template <class Actions>
void require_reachable_goal(const TrainerParams& params, const Actions& actions) {
  double fastest = 0.0;
  for (std::size_t a = 0; a < actions.size(); ++a) {
    fastest = std::max(fastest, actions[a].linear);
  }
  const double reach = static_cast<double>(params.max_steps) * params.control_period_s * fastest;
  if (!(reach >= params.episode_length_m)) {
    throw_invalid_parameter(
        "TrainerParams.max_steps", params.max_steps,
        fmt::format("cannot reach episode_length_m = {} m: {} steps of {} s at {} m/s cover {} m",
                    params.episode_length_m, params.max_steps, params.control_period_s, fastest,
                    reach));
  }
}

}  // namespace qrecover
