// The trainer: runs episodes of observe -> bin -> choose -> command -> wait -> observe ->
// reward -> update on any RobotIO. Components are template parameters (policy-based design);
// the defaults are the seed's optimised configuration.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/error.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/q_learner.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/random.hpp"
#include "qrecover/robot/recovery_guard.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/table/q_table.hpp"
#include "qrecover/training/episode_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>

namespace qrecover {

struct TrainerParams {
  double episode_length_m = 4.0;  ///< progress at which an episode terminates (the goal)
  std::size_t max_steps = 300;    ///< decisions before an episode is truncated
  /// Consecutive ticks without a usable pose before the episode is aborted (robot stopped).
  std::size_t max_stale_ticks = 5;
  CombinedAngle angle{};
  QLearningParams learning{};
  RecoveryGuardParams guard{};
  PassCriterion pass{};
  bool record_steps = true;  ///< keep every step in EpisodeRecord::steps
  std::uint64_t seed = 0;    ///< seeds every random choice of the trainer

  void validate() const {
    detail::require_parameter(std::isfinite(episode_length_m) && episode_length_m > 0.0,
                              "TrainerParams.episode_length_m", episode_length_m, "must be > 0");
    detail::require_parameter(max_steps >= 1, "TrainerParams.max_steps", max_steps, "must be >= 1");
    angle.validate();
    learning.validate();
    guard.validate();
    pass.validate();
  }
};

template <class ExplorerT = LeastVisitedExplorer, class RateT = VisitCountRate,
          class RewardT = CentredBinReward, class EncoderT = AngleState<>,
          class ActionsT = SeedActionSet, class Generator = Rng>
class Trainer {
public:
  using Explorer = ExplorerT;
  using Rate = RateT;
  using Reward = RewardT;
  using Encoder = EncoderT;
  using Actions = ActionsT;
  using Table = QTable<Encoder::static_states, Actions::static_actions>;

  explicit Trainer(TrainerParams params, Actions actions = seed_actions(), Explorer explorer = {},
                   Rate rate = {}, Reward reward = {}, Encoder encoder = Encoder{})
      : params_(validated(params)),
        actions_(std::move(actions)),
        explorer_(std::move(explorer)),
        learner_(params_.learning, std::move(rate)),
        reward_(std::move(reward)),
        encoder_(std::move(encoder)),
        guard_(params_.guard),
        table_(encoder_.state_count(), actions_.size()),
        rng_(params_.seed) {
    explorer_.validate();
    if constexpr (has_validate<Reward>::value) {
      reward_.validate();
    }
  }

  /// Runs one episode into `out` (its step buffer is reused: no allocation after the first).
  template <class Robot, class PathT>
  const EpisodeSummary& run_episode(Robot& robot, const PathT& path, EpisodeMode mode,
                                    EpisodeRecord& out) {
    static_assert(check_robot_io<Robot>());
    out.steps.clear();
    if (params_.record_steps) {
      out.steps.reserve(params_.max_steps);
    }
    EpisodeSummary& summary = out.summary;
    summary = EpisodeSummary{};
    summary.index = episodes_started_;
    summary.training_episodes_before = training_episodes_;
    summary.mode = mode;

    StopOnExit<Robot> stop_on_exit{robot};
    if (!robot.begin_episode(EpisodeStart{episodes_started_, mode})) {
      summary.abort_reason = AbortReason::refused;
      return summary;
    }
    ++episodes_started_;
    if (mode == EpisodeMode::train) {
      ++training_episodes_;  // schedules see the episodes completed *before* this one
    }
    const double goal = std::min(params_.episode_length_m, static_cast<double>(path.length()));
    detail::CrossTrackStats stats;
    stats.reset(goal - params_.pass.window_m);
    summary.end = run_steps(robot, path, goal, out, stats);
    stats.write(summary);
    summary.passed = summary.end == EpisodeEnd::terminated && summary.window_steps > 0 &&
                     summary.window_max_abs_cross_track_m < params_.pass.tolerance_m;
    return summary;
  }

  /// Convenience form that returns a fresh record (allocates; prefer the overload above in loops).
  template <class Robot, class PathT>
  EpisodeRecord run_episode(Robot& robot, const PathT& path, EpisodeMode mode) {
    EpisodeRecord record;
    run_episode(robot, path, mode, record);
    return record;
  }

  const Table& table() const noexcept { return table_; }
  Table& table() noexcept { return table_; }
  const Actions& actions() const noexcept { return actions_; }
  const Encoder& encoder() const noexcept { return encoder_; }
  const Explorer& explorer() const noexcept { return explorer_; }
  const QLearner<Rate>& learner() const noexcept { return learner_; }
  const TrainerParams& params() const noexcept { return params_; }
  Generator& rng() noexcept { return rng_; }

  /// Training episodes run so far; schedules (learning rate, epsilon) follow it. Set it when
  /// resuming from a saved table.
  std::size_t training_episodes() const noexcept { return training_episodes_; }
  void set_training_episodes(std::size_t n) noexcept { training_episodes_ = n; }
  std::size_t episodes_started() const noexcept { return episodes_started_; }

private:
  template <class T, class = void>
  struct has_validate : std::false_type {};
  template <class T>
  struct has_validate<T, std::void_t<decltype(std::declval<const T&>().validate())>>
      : std::true_type {};

  /// Sends stop_command when an episode ends, by any path (including an exception).
  template <class Robot>
  struct StopOnExit {
    explicit StopOnExit(Robot& r) noexcept : robot(r) {}
    StopOnExit(const StopOnExit&) = delete;
    StopOnExit& operator=(const StopOnExit&) = delete;
    ~StopOnExit() {
      try {
        robot.command(stop_command);
      } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
      }
    }
    Robot& robot;
  };

  static const TrainerParams& validated(const TrainerParams& p) {
    p.validate();
    return p;
  }

  template <class Robot, class PathT>
  EpisodeEnd run_steps(Robot& robot, const PathT& path, double goal, EpisodeRecord& out,
                       detail::CrossTrackStats& stats) {
    EpisodeSummary& summary = out.summary;
    const std::size_t schedule_episode = summary.training_episodes_before;
    const bool train = summary.mode == EpisodeMode::train;
    explorer_.begin_episode(schedule_episode);
    greedy_.begin_episode(schedule_episode);
    guard_.reset();

    // An observation still to be binned: the first one, or the one after a gap in the poses.
    // Every other step starts in the previous step's next state, so each observation is
    // binned once and none is copied.
    std::optional<Observation> resumed = wait_for_observation(robot, path, summary);
    if (!resumed) {
      return EpisodeEnd::aborted;
    }
    summary.start_pose = resumed->pose;
    EncodedState encoded{};

    for (std::size_t step = 0; step < params_.max_steps; ++step) {
      if (resumed) {
        encoded = encoder_.encode(*resumed);
        resumed.reset();
      }
      const std::optional<std::size_t> forced =
          guard_.check(encoded.angle_bin, encoder_.angle_bin_count(), actions_);
      std::size_t action = 0;
      if (forced) {
        action = *forced;
      } else if (train) {
        action = explorer_.choose(table_, encoded.state, rng_);
      } else {
        action = greedy_.choose(table_, encoded.state, rng_);
      }

      robot.command(actions_[action]);
      if (!robot.wait_for_tick()) {
        summary.abort_reason = AbortReason::shutdown;
        return EpisodeEnd::aborted;
      }
      const std::optional<Observation> next = observe(robot, path, action);
      if (!next) {
        // No trustworthy pose: stop, learn nothing from this step, resume from the next pose.
        resumed = wait_for_observation(robot, path, summary);
        if (!resumed) {
          return EpisodeEnd::aborted;
        }
        guard_.reset();
        continue;
      }

      const EncodedState next_encoded = encoder_.encode(*next);
      const double reward =
          reward_(RewardInput{*next, next_encoded, encoder_.angle_bin_count(), action});
      if (!std::isfinite(reward)) {  // in every mode: no NaN reaches the summary either
        detail::throw_invalid_input("reward", reward, "must be finite");
      }
      const bool terminated = next->error.progress >= goal;
      const bool learn = train && !forced;
      if (learn) {
        learner_.update(table_,
                        Transition{encoded.state, action, reward, next_encoded.state, terminated},
                        schedule_episode);
      }

      ++summary.steps;
      summary.guarded_steps += forced ? 1U : 0U;
      summary.learned_steps += learn ? 1U : 0U;
      summary.total_reward += reward;
      summary.progress_m = next->error.progress;
      stats.add(next->error.cross_track, next->error.progress);
      if (params_.record_steps) {
        out.steps.push_back(StepRecord{step, next->pose, encoded.state, action, reward,
                                       next->error.cross_track, next->combined_angle,
                                       next->error.progress, forced.has_value(), learn});
      }
      if (terminated) {
        return EpisodeEnd::terminated;
      }
      encoded = next_encoded;
    }
    return EpisodeEnd::truncated;
  }

  template <class Robot, class PathT>
  std::optional<Observation> observe(Robot& robot, const PathT& path,
                                     std::size_t previous_action) const {
    const std::optional<Pose2D> pose = robot.pose();
    if (!pose || !is_finite(*pose)) {
      return std::nullopt;
    }
    Observation obs;
    obs.pose = *pose;
    obs.error = path.project(*pose);
    obs.combined_angle = params_.angle(obs.error);
    obs.previous_action = previous_action;
    return obs;
  }

  /// Holds the robot still until a usable pose arrives; nullopt (and the reason in `summary`)
  /// when it does not within max_stale_ticks ticks or the robot shuts down.
  template <class Robot, class PathT>
  std::optional<Observation> wait_for_observation(Robot& robot, const PathT& path,
                                                  EpisodeSummary& summary) const {
    std::size_t stale = 0;
    for (;;) {
      std::optional<Observation> obs = observe(robot, path, actions_.neutral());
      if (obs) {
        return obs;
      }
      robot.command(stop_command);
      ++summary.stale_ticks;
      if (++stale > params_.max_stale_ticks) {
        summary.abort_reason = AbortReason::stale_pose;
        return std::nullopt;
      }
      if (!robot.wait_for_tick()) {
        summary.abort_reason = AbortReason::shutdown;
        return std::nullopt;
      }
    }
  }

  TrainerParams params_;
  Actions actions_;
  Explorer explorer_;
  QLearner<Rate> learner_;
  Reward reward_;
  Encoder encoder_;
  GreedyExplorer greedy_{};
  RecoveryGuard guard_;
  Table table_;
  Generator rng_;
  std::size_t training_episodes_ = 0;
  std::size_t episodes_started_ = 0;
};

}  // namespace qrecover
