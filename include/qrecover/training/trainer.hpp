// The trainer: runs episodes of observe -> bin -> choose -> command -> wait -> observe ->
// reward -> update on any RobotIO. Components are template parameters (policy-based design);
// the defaults are the seed's optimised configuration.
#pragma once

#include "qrecover/action/action_set.hpp"
#include "qrecover/action/command_trim.hpp"
#include "qrecover/action/feed_forward.hpp"
#include "qrecover/concepts.hpp"
#include "qrecover/detail/detect.hpp"
#include "qrecover/error.hpp"
#include "qrecover/explore/explorers.hpp"
#include "qrecover/geometry/combined_angle.hpp"
#include "qrecover/geometry/path.hpp"
#include "qrecover/learning/learning_rate.hpp"
#include "qrecover/learning/q_learner.hpp"
#include "qrecover/learning/reward.hpp"
#include "qrecover/random.hpp"
#include "qrecover/robot/command_latency.hpp"
#include "qrecover/robot/lane_shield.hpp"
#include "qrecover/robot/recovery_guard.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/state/state_encoder.hpp"
#include "qrecover/table/q_table.hpp"
#include "qrecover/training/adaptation.hpp"
#include "qrecover/training/components.hpp"
#include "qrecover/training/convergence.hpp"
#include "qrecover/training/episode_record.hpp"
#include "qrecover/training/trainer_params.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <utility>

namespace qrecover {

template <class C = DefaultComponents>
QRECOVER_REQUIRES(LearningRate<typename C::Rate>&& Reward<typename C::Reward>&&
                      StateEncoder<typename C::Encoder>&& RandomGenerator<typename C::Generator>&&
                          Explorer<typename C::Explorer,
                                   QTable<C::Encoder::static_states, C::Actions::static_actions>,
                                   typename C::Generator>)
class Trainer {
public:
  using Actions = typename C::Actions;
  using Explorer = typename C::Explorer;
  using Rate = typename C::Rate;
  using Reward = typename C::Reward;
  using Encoder = typename C::Encoder;
  using Generator = typename C::Generator;
  using Table = QTable<Encoder::static_states, Actions::static_actions>;
  static_assert(check_explorer<Explorer, Table, Generator>());  // C++17: what is missing

  explicit Trainer(TrainerParams params, Actions actions = default_actions(),
                   Explorer explorer = {}, Rate rate = {}, Reward reward = {},
                   Encoder encoder = Encoder{})
      : params_(validated(params)),
        actions_(std::move(actions)),
        explorer_(std::move(explorer)),
        learner_(params_.learning, std::move(rate)),
        reward_(std::move(reward)),
        encoder_(std::move(encoder)),
        greedy_{params_.exploit_tried_only},
        guard_(params_.guard),
        trim_(params_.trim),
        table_(encoder_.state_count(), actions_.size()),
        rng_(params_.seed),
        convergence_(params_.convergence),
        adaptation_(params_.adaptation),
        latency_(LatencySplit::of(params_.latency_s, params_.control_period_s)),
        reward_delay_(params_.delay_reward ? latency_.periods_to_act() : 0),
        // Only the prediction reads the base's model: without it, nothing to follow.
        base_(latency_, params_.control_period_s,
              params_.predict_state ? params_.acceleration : AccelerationLimits{}),
        shield_(params_.lane, params_.angle, base_, TrainerParams::max_predicted_periods) {
    explorer_.validate();
    if constexpr (detail::has_reserve_v<Explorer>) {
      explorer_.reserve(table_.states(), table_.actions());
    }
    if (params_.initial_value != 0.0) {
      for (std::size_t st = 0; st < table_.states(); ++st) {
        for (std::size_t a = 0; a < table_.actions(); ++a) {
          table_.set_value(st, a, params_.initial_value);
        }
      }
    }
    if constexpr (detail::has_validate_v<Reward>) {
      reward_.validate();
    }
    require_reachable_goal(params_, actions_);
  }

  /// Runs one episode into `out` (its step buffer is reused: no allocation after the first).
  /// `on_step(const StepEvent&)` sees every step as it is taken (telemetry, plots); it must not
  /// throw for the robot's sake, though the robot is stopped if it does.
  template <QRECOVER_CONCEPT(RobotIO) Robot, QRECOVER_CONCEPT(Path) PathT,
            class OnStep = IgnoreSteps>
  const EpisodeSummary& run_episode(Robot& robot, const PathT& path, EpisodeMode mode,
                                    EpisodeRecord& out, OnStep&& on_step = {}) {
    static_assert(check_robot_io<Robot>());
    require_path_fits(params_, static_cast<double>(path.length()));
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
    CrossTrackStats stats;
    stats.reset(params_.pass, goal);
    summary.end = run_steps(robot, path, goal, begins_in_motion(robot), out, stats, on_step);
    stats.write(summary);
    if (mode == EpisodeMode::evaluate && summary.end != EpisodeEnd::aborted) {
      convergence_.follow(summary, table_);
    }
    return summary;
  }

  /// Re-opens learning for a changed damage (adaptation.hpp), also when told so: visit counts
  /// and values as AdaptationParams says, exploring resumed, the best table dropped.
  void reopen_learning() {
    adaptation_.reopen(table_, params_.initial_value);
    if constexpr (detail::has_reopen_v<Explorer>) {
      explorer_.reopen(adaptation_.params().keep_visits);
    }
    convergence_.reset();
  }
  const Adaptation& adaptation() const noexcept { return adaptation_; }

  /// True while training episodes explore (see ConvergenceParams::greedy_after_passes).
  bool exploring() const noexcept { return convergence_.exploring(); }
  /// Passing evaluations in a row (an aborted evaluation neither passes nor ends the run);
  /// re-opening learning starts it again. run_session's stop rule reads it.
  std::size_t passes_in_a_row() const noexcept { return convergence_.passes_in_a_row(); }

  /// Convenience form that returns a fresh record (allocates; prefer the overload above in loops).
  template <QRECOVER_CONCEPT(RobotIO) Robot, QRECOVER_CONCEPT(Path) PathT>
  EpisodeRecord run_episode(Robot& robot, const PathT& path, EpisodeMode mode) {
    EpisodeRecord record;
    run_episode(robot, path, mode, record);
    return record;
  }

  /// The learned policy for one's own control loop: the greedy command for `pose` on `path`,
  /// with the recovery guard and the lane as in an evaluation. Call begin_acting() before each run.
  template <class PathT>
  VelocityCommand act(const Pose2D& pose, const PathT& path) {
    if (!is_finite(pose)) {
      throw_invalid_input("Trainer::act pose",
                          fmt::format("({}, {}, {})", pose.x, pose.y, pose.yaw), "must be finite");
    }
    advance_base();  // a control period since the last call
    if (shield_.enabled()) {
      shield_.observe(pose);
    }
    const Observation observation = observation_of(pose, path, acting_previous_);
    const EncodedState encoded = encoder_.encode(observation);
    const std::optional<std::size_t> forced =
        guard_.check(encoded.angle_bin, encoder_.angle_bin_count(), actions_);
    if (!forced) {
      trim_.adapt(observation.error.cross_track, observation.combined_angle,
                  params_.control_period_s);
    }
    acting_previous_ = forced ? *forced : greedy_.choose(table_, encoded.state, rng_);
    keep_in_lane(observation, path, acting_previous_);
    const VelocityCommand command = command_for(acting_previous_, observation);
    sent_.push(command);
    return command;
  }
  /// Forgets what act() carried from the previous call (guard count, previous action, commands
  /// in flight: the robot is at rest; the lane's latency and position: a run acts from the
  /// table, the trim and the lane's damage, as one loaded from its file does).
  void begin_acting() noexcept {
    guard_.reset();
    acting_previous_ = actions_.neutral();
    sent_.clear();
    base_.reset();
    shield_.begin_run();
  }

  /// The lane: what it measured (the damage, the latency it fitted: LatencyFit::switches()).
  const LaneShield& lane() const noexcept { return shield_; }
  /// To start it from what an earlier run measured (LaneShield::recall), as a table's load does.
  LaneShield& lane() noexcept { return shield_; }
  const Table& table() const noexcept { return table_; }
  Table& table() noexcept { return table_; }
  const Actions& actions() const noexcept { return actions_; }
  const Encoder& encoder() const noexcept { return encoder_; }
  const Explorer& explorer() const noexcept { return explorer_; }
  /// The learned trim (TrimParams); restore it with trim().set_rate_rad_s when resuming.
  const CommandTrim& trim() const noexcept { return trim_; }
  CommandTrim& trim() noexcept { return trim_; }
  const QLearner<Rate>& learner() const noexcept { return learner_; }
  const TrainerParams& params() const noexcept { return params_; }
  Generator& rng() noexcept { return rng_; }

  /// Training episodes run so far; schedules (learning rate, epsilon) follow it. Set it when
  /// resuming from a saved table.
  std::size_t training_episodes() const noexcept { return training_episodes_; }
  void set_training_episodes(std::size_t n) noexcept { training_episodes_ = n; }
  std::size_t episodes_started() const noexcept { return episodes_started_; }

private:
  /// A decision whose reward is still to be measured.
  struct PendingUpdate {
    std::size_t state = 0;
    std::size_t action = 0;
    std::size_t next_state = 0;
    bool learn = false;
  };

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

  /// Only the seed's nine actions have a default; other action sets must be passed.
  static Actions default_actions() {
    static_assert(std::is_same_v<Actions, SeedActionSet>,
                  "Trainer: pass the actions; only SeedActionSet defaults (to seed_actions())");
    return seed_actions();
  }

  static const TrainerParams& validated(const TrainerParams& p) {
    p.validate();
    return p;
  }

  template <class Robot, class PathT, class OnStep>
  EpisodeEnd run_steps(Robot& robot, const PathT& path, double goal, bool in_motion,
                       EpisodeRecord& out, CrossTrackStats& stats, OnStep& on_step) {
    EpisodeSummary& summary = out.summary;
    const std::size_t schedule_episode = summary.training_episodes_before;
    const bool train = summary.mode == EpisodeMode::train;
    const bool explore = exploring();
    explorer_.begin_episode(schedule_episode);
    greedy_.begin_episode(schedule_episode);
    guard_.reset();
    if (!in_motion) {  // an episode starts at rest, unless the robot says otherwise
      sent_.clear();
      base_.reset();
    }
    pending_.clear(PendingUpdate{});

    // The observation the next decision is made on, and whether it still needs binning: the
    // first one, or the one after a gap in the poses. Every other step starts in the previous
    // step's next state, so each observation is binned once.
    std::optional<Observation> current = wait_for_observation(robot, path, summary);
    if (!current) {
      return EpisodeEnd::aborted;
    }
    summary.start_pose = current->pose;
    if (!in_motion) {  // else the lane's series goes on: it saw this pose end the last period
      shield_.start(current->pose);
    }
    bool needs_binning = true;
    EncodedState encoded{};

    for (std::size_t step = 0; step < params_.max_steps; ++step) {
      if (needs_binning) {
        encoded = encoder_.encode(*current);
        needs_binning = false;
      }
      const std::optional<std::size_t> forced =
          guard_.check(encoded.angle_bin, encoder_.angle_bin_count(), actions_);
      std::size_t action = 0;
      if (forced) {
        action = *forced;
      } else if (train && explore) {
        action = explorer_.choose(table_, encoded.state, rng_);
      } else {
        action = greedy_.choose(table_, encoded.state, rng_);
      }
      const std::size_t wanted = action;
      const bool shielded = keep_in_lane(*current, path, action);

      const VelocityCommand command = command_for(action, *current);
      send(robot, command);
      if (!tick(robot)) {
        summary.abort_reason = AbortReason::shutdown;
        return EpisodeEnd::aborted;
      }
      const std::optional<Observation> next = observe(robot, path, action);
      if (shield_.enabled() && next) {
        shield_.observe(next->pose);
      }
      if (!next) {
        // No trustworthy pose: stop, learn nothing from this step, resume from the next pose
        // (the lane measures nothing across the gap either).
        shield_.break_series();
        current = wait_for_observation(robot, path, summary);
        if (!current) {
          return EpisodeEnd::aborted;
        }
        needs_binning = true;
        guard_.reset();
        pending_.clear(PendingUpdate{});  // their measurements would come after the gap
        continue;
      }

      if (!forced) {
        trim_.adapt(next->error.cross_track, next->combined_angle, params_.control_period_s);
      }
      const EncodedState next_encoded = encoder_.encode(*next);
      const bool terminated = next->error.progress >= goal;
      const bool learn = train && !forced;
      if (shielded && learn && shield_.params().learn_refusals) {
        learn_refusal(*current, encoded.state, wanted, schedule_episode);
      }
      double reward = 0.0;
      double td_error = 0.0;
      bool updated =
          false;  // the table learnt at this step (with a reward delay: an older decision)
      if (reward_delay_ == 0) {
        reward =
            checked_reward(RewardInput{*next, next_encoded, encoder_.angle_bin_count(), action});
        if (learn) {
          td_error =
              learn_from(Transition{encoded.state, action, reward, next_encoded.state, terminated},
                         schedule_episode);
          updated = true;
        }
      } else {
        // This step's measurement shows the command of reward_delay_ steps ago in full.
        pending_.push(PendingUpdate{encoded.state, action, next_encoded.state, learn});
        if (pending_.size() > reward_delay_) {
          const PendingUpdate& due = pending_.ago(reward_delay_);
          Observation measured = *next;
          measured.combined_angle = params_.angle(measured.error);
          reward = checked_reward(RewardInput{measured, encoder_.encode(measured),
                                              encoder_.angle_bin_count(), due.action});
          if (due.learn) {
            td_error = learn_from(Transition{due.state, due.action, reward, due.next_state, false},
                                  schedule_episode);
            updated = true;
          }
        }
      }

      if (updated &&
          adaptation_.observe(td_error, next->error.cross_track, training_episodes_, step)) {
        reopen_learning();
      }
      ++summary.steps;
      summary.guarded_steps += forced ? 1U : 0U;
      summary.shielded_steps += shielded ? 1U : 0U;
      summary.learned_steps += updated ? 1U : 0U;
      summary.total_reward += reward;
      summary.progress_m = next->error.progress;
      stats.add(next->error.cross_track, next->error.progress, shielded);
      if (params_.record_steps) {
        out.steps.push_back(StepRecord{
            step, next->pose, encoded.state, action, reward, next->error.cross_track,
            next->combined_angle, next->error.progress, forced.has_value(), shielded, updated});
      }
      on_step(StepEvent{step, summary.mode, *current, encoded, action, command, *next, next_encoded,
                        reward, td_error, forced.has_value(), shielded, updated, terminated});
      if (terminated) {
        return EpisodeEnd::terminated;
      }
      current = next;
      encoded = next_encoded;
    }
    return EpisodeEnd::truncated;
  }

  /// The command sent for `action` decided on `at`: the action, trimmed, on top of the path's
  /// feed-forward (training, evaluation and act() alike).
  VelocityCommand command_for(std::size_t action, const Observation& at) const noexcept {
    return with_feed_forward(trim_.apply(actions_[action]), at.feed_forward_curvature);
  }

  /// The model of the base moves on by a period, and so do the lane's (LatencyFit).
  void advance_base() noexcept {
    base_.advance(sent_);
    if (shield_.enabled()) {
      shield_.advance(sent_);
    }
  }

  /// The lane's say on the action about to be sent, decided on `at` (LaneShield); true when it
  /// replaced it.
  template <class PathT>
  bool keep_in_lane(const Observation& at, const PathT& path, std::size_t& action) const {
    if (!shield_.enabled()) {
      return false;
    }
    const ShieldDecision d = shield_.check(at, path, sent_, actions_, trim_, action);
    action = d.action;
    return d.overridden;
  }

  /// The lane refused `refused` in `state`: learnt as a step that leaves the lane and ends there
  /// (LaneParams::learn_refusals).
  void learn_refusal(const Observation& at, std::size_t state, std::size_t refused,
                     std::size_t schedule_episode) {
    const Observation out = shield_.leaving(at, refused);
    const EncodedState out_encoded = encoder_.encode(out);
    const double reward =
        checked_reward(RewardInput{out, out_encoded, encoder_.angle_bin_count(), refused});
    learn_from(Transition{state, refused, reward, out_encoded.state, true}, schedule_episode);
  }

  /// The one place the table learns: the update, and the transition for an explorer that counts.
  double learn_from(const Transition& t, std::size_t schedule_episode) {
    if constexpr (detail::has_observe_v<Explorer>) {
      explorer_.observe(t.state, t.action, t.next_state);
    }
    return learner_.update(table_, t, schedule_episode);
  }

  double checked_reward(const RewardInput& in) const {
    const double reward = reward_(in);
    if (!std::isfinite(reward)) {  // in every mode: no NaN reaches the summary either
      throw_invalid_input("reward", reward, "must be finite");
    }
    return reward;
  }

  /// Every command goes through here: the prediction needs the commands in flight.
  template <class Robot>
  void send(Robot& robot, const VelocityCommand& command) {
    robot.command(command);
    sent_.push(command);
  }
  /// Every wait for the next period goes through here: the model of the base moves on with it.
  template <class Robot>
  bool tick(Robot& robot) {
    if (!robot.wait_for_tick()) {
      return false;
    }
    advance_base();
    return true;
  }

  template <class Robot, class PathT>
  std::optional<Observation> observe(Robot& robot, const PathT& path,
                                     std::size_t previous_action) const {
    const std::optional<Pose2D> pose = robot.pose();
    if (!pose || !is_finite(*pose)) {
      return std::nullopt;
    }
    return observation_of(*pose, path, previous_action);
  }

  template <class PathT>
  Observation observation_of(const Pose2D& pose, const PathT& path,
                             std::size_t previous_action) const {
    Observation obs;
    obs.pose = pose;
    obs.error = path.project(pose);
    // The next command acts for a period from where it lands.
    const double acts_over_m =
        std::fabs(actions_[actions_.neutral()].linear) * params_.control_period_s;
    if (params_.predict_state && !latency_.none()) {
      const Pose2D lands = base_.predict(pose, sent_);
      const PathError predicted = path.project(lands);
      obs.combined_angle = params_.angle(predicted);
      obs.feed_forward_curvature = feed_forward_curvature(path, lands, predicted, acts_over_m);
    } else {
      obs.combined_angle = params_.angle(obs.error);
      obs.feed_forward_curvature = feed_forward_curvature(path, pose, obs.error, acts_over_m);
    }
    obs.previous_action = previous_action;
    return obs;
  }

  /// Holds the robot still until a usable pose arrives; nullopt (and the reason in `summary`)
  /// when it does not within max_stale_ticks ticks or the robot shuts down.
  template <class Robot, class PathT>
  std::optional<Observation> wait_for_observation(Robot& robot, const PathT& path,
                                                  EpisodeSummary& summary) {
    std::size_t stale = 0;
    for (;;) {
      std::optional<Observation> obs = observe(robot, path, actions_.neutral());
      if (obs) {
        return obs;
      }
      send(robot, stop_command);
      shield_.break_series();
      ++summary.stale_ticks;
      if (++stale > params_.max_stale_ticks) {
        summary.abort_reason = AbortReason::stale_pose;
        return std::nullopt;
      }
      if (!tick(robot)) {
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
  GreedyExplorer greedy_;
  RecoveryGuard guard_;
  CommandTrim trim_;
  Table table_;
  Generator rng_;
  std::size_t training_episodes_ = 0;
  std::size_t episodes_started_ = 0;
  std::size_t acting_previous_ = actions_.neutral();
  Convergence<Table> convergence_;
  Adaptation adaptation_;
  LatencySplit latency_;
  std::size_t reward_delay_ = 0;  ///< steps from a decision to the measurement that rewards it
  NominalBase base_;              ///< what the prediction knows of the robot
  LaneShield shield_;
  /// The commands in flight and the one before them (NominalBase::advance).
  CommandHistory<TrainerParams::max_predicted_periods + 2> sent_;
  /// Decisions waiting for their reward (delay_reward), newest first.
  RecentValues<PendingUpdate, TrainerParams::max_predicted_periods + 2> pending_;
};

}  // namespace qrecover
