// The train/evaluate protocol every program runs (qrecover-sim train and experiment, the ROS
// node, the quickstart): train, evaluate greedily on a schedule, stop on a rule, and compute
// the learning metrics of docs/metrics.md from the evaluations, once, here.
#pragma once

#include "qrecover/detail/detect.hpp"
#include "qrecover/enum_names.hpp"
#include "qrecover/error.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/training/adaptation.hpp"
#include "qrecover/training/episode_record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace qrecover {

struct SessionParams {
  /// The budget: training episodes at most; in an evaluate_only session, evaluations.
  std::size_t episodes = 30;
  /// Learn nothing: run `episodes` greedy evaluations (a deployed robot, or a check of a table).
  bool evaluate_only = false;
  /// A greedy evaluation after every N-th training episode of the trainer; 0: never.
  std::size_t eval_every = 2;
  bool evaluate_first = false;  ///< a greedy evaluation before the first training episode
  bool evaluate_last = false;   ///< one after the last training episode when none is due there
  /// End the session after this many passing evaluations in a row (the trainer's count,
  /// Trainer::passes_in_a_row); 0: spend the whole budget.
  std::size_t stop_after_passes = 0;
  /// begin_episode() refusals (a reset that failed) retried before the session ends.
  std::size_t retries_after_refusal = 0;
  /// For the re-adaptation metric: training episodes of this session before the damage changed.
  std::optional<std::size_t> damage_change_after;
  /// Tell the trainer when the damage changed (its owner knows: a new wheel, a load): call its
  /// reopen_learning() before the first training episode after damage_change_after.
  bool reopen_at_change = false;

  void validate() const {
    require_parameter(episodes >= 1, "SessionParams.episodes", episodes, "must be >= 1");
    require_parameter(!reopen_at_change || damage_change_after.has_value(),
                      "SessionParams.reopen_at_change", reopen_at_change,
                      "needs damage_change_after");
  }
};

/// Why an episode ran, as the per-episode callback is told.
enum class EpisodeRole {
  training,
  first_evaluation,      ///< SessionParams::evaluate_first
  scheduled_evaluation,  ///< after every eval_every-th training episode (or evaluate_only)
  last_evaluation,       ///< SessionParams::evaluate_last
};

enum class SessionEnd {
  budget,      ///< every episode of the budget ran
  learned,     ///< stop_after_passes passing evaluations in a row
  stopped,     ///< the callback returned false
  robot_gone,  ///< refused to start, shut down, or never gave a usable pose
};

inline constexpr KindName<SessionEnd> session_end_names[] = {
    {SessionEnd::budget, "budget"},
    {SessionEnd::learned, "learned"},
    {SessionEnd::stopped, "stopped"},
    {SessionEnd::robot_gone, "robot_gone"}};
inline constexpr const auto& names_of(SessionEnd /*tag*/) noexcept { return session_end_names; }
inline const char* to_string(SessionEnd end) noexcept { return kind_name(end); }

/// The session so far; final once run_session returns. See docs/metrics.md.
struct SessionResult {
  std::size_t training_episodes = 0;  ///< run in this session
  std::size_t evaluations = 0;
  std::size_t passed_evaluations = 0;
  /// The trainer's training-episode count at the first passing evaluation.
  std::optional<std::size_t> episodes_to_learn;
  /// Evaluations that failed after the first pass and before any damage change (the seed's
  /// "forgetting").
  std::size_t failed_after_learning = 0;
  /// Training episodes after the damage change until an evaluation passed again.
  std::optional<std::size_t> readapt_episodes;
  /// Changes the trainer's detector reported (training/adaptation.hpp), and how many of them
  /// came before the damage changed (false alarms).
  std::size_t detections = 0;
  std::size_t detections_before_change = 0;
  /// The first detection after the change: in the n-th training episode after it (1: the first
  /// with the new damage), after this many training steps with the new damage.
  std::optional<std::size_t> detect_episodes;
  std::optional<std::size_t> detect_steps;
  /// The episode just run, for the per-episode callback: the detections in it and the first
  /// of them (0 and none for an evaluation).
  std::size_t episode_detections = 0;
  std::optional<ChangeDetection> episode_detection;
  std::optional<EpisodeSummary> last_evaluation;
  /// How far the robot left the path (the largest |cross-track|, m): in the session's first
  /// training episode, in all its training episodes, and in all its episodes, evaluations too.
  std::optional<double> first_training_max_cross_track_m;
  double training_max_cross_track_m = 0.0;
  double max_cross_track_m = 0.0;
  SessionEnd end = SessionEnd::budget;

  bool learned() const noexcept { return episodes_to_learn.has_value(); }
  bool forgot() const noexcept { return failed_after_learning > 0; }
  bool aborted() const noexcept {
    return end == SessionEnd::stopped || end == SessionEnd::robot_gone;
  }
  /// The last evaluation's RMS cross-track (evaluation_rms_m); NaN-free: 0 when none ran.
  double final_rms_m() const noexcept {
    return last_evaluation ? evaluation_rms_m(*last_evaluation) : 0.0;
  }
  bool final_passed() const noexcept { return last_evaluation && last_evaluation->passed; }
};

/// The line every program prints for an episode in which the trainer's detector fired (none for
/// another): where, and when the session knows the change (SessionParams::damage_change_after),
/// the delay of the first detection after it. One wording for the simulator and the ROS node.
inline std::optional<std::string> detection_line(const SessionResult& r) {
  if (!r.episode_detection) {
    return std::nullopt;
  }
  const ChangeDetection& d = *r.episode_detection;
  std::string line = fmt::format("damage change detected in training episode {} at step {}",
                                 d.training_episode, d.step);
  if (r.episode_detections > 1) {
    line += fmt::format(" ({} detections in it)", r.episode_detections);
  }
  line += ": learning re-opened";
  // The first detection after the change is this episode's when none came between.
  if (r.detect_steps && r.detections - r.episode_detections == r.detections_before_change) {
    line += fmt::format("; {} training steps after the change (training episode {} after it)",
                        *r.detect_steps, *r.detect_episodes);
  }
  return line;
}

/// What the per-episode callback sees.
struct SessionEvent {
  const EpisodeRecord& record;
  EpisodeRole role;
  const SessionResult& session;  ///< already counting this episode
};

namespace detail {
/// Nothing more can be run: the robot is gone or never produced a usable pose.
inline bool ends_session(const EpisodeSummary& s) noexcept {
  return s.end == EpisodeEnd::aborted && (s.abort_reason == AbortReason::refused ||
                                          s.abort_reason == AbortReason::shutdown || s.steps == 0);
}

/// The metrics' one definition: what an evaluation after `session_training` training episodes
/// of this session (the trainer at `trainer_training`) adds to the result.
inline void count_evaluation(SessionResult& r, const EpisodeSummary& s,
                             std::size_t trainer_training, std::size_t session_training,
                             const std::optional<std::size_t>& change_after) {
  ++r.evaluations;
  r.last_evaluation = s;
  const bool after_change = change_after && session_training > *change_after;
  if (s.passed) {
    ++r.passed_evaluations;
    if (!r.episodes_to_learn) {
      r.episodes_to_learn = trainer_training;
    }
    if (after_change && !r.readapt_episodes) {
      r.readapt_episodes = session_training - *change_after;
    }
  } else if (r.episodes_to_learn && !after_change) {
    ++r.failed_after_learning;
  }
}

/// How far the episode just run left the path, into the session's excursion metrics.
inline void count_excursion(SessionResult& r, const EpisodeSummary& s) noexcept {
  if (s.steps == 0) {
    return;  // refused, or no pose ever came: the robot did not drive
  }
  const double reach = s.max_abs_cross_track_m;
  r.max_cross_track_m = std::max(r.max_cross_track_m, reach);
  if (s.mode == EpisodeMode::train) {
    r.training_max_cross_track_m = std::max(r.training_max_cross_track_m, reach);
    if (!r.first_training_max_cross_track_m) {
      r.first_training_max_cross_track_m = reach;
    }
  }
}

/// What the trainer's change detector reported during the training episode just counted (the
/// session's training_episodes-th, of `steps` steps), and the training steps after the change
/// so far in `steps_after_change`.
template <class TrainerT>
void count_detections(SessionResult& r, const TrainerT& trainer, std::size_t detections_before,
                      std::size_t steps, const std::optional<std::size_t>& change_after,
                      std::size_t& steps_after_change) {
  const bool after_change = change_after && r.training_episodes > *change_after;
  if constexpr (has_adaptation_v<TrainerT>) {
    const std::size_t found = trainer.adaptation().detections() - detections_before;
    r.detections += found;
    r.episode_detections = found;
    if (found > 0) {
      r.episode_detection = trainer.adaptation().first_in_episode();
    }
    if (found > 0 && !after_change) {
      r.detections_before_change += found;
    } else if (found > 0 && !r.detect_episodes) {
      r.detect_episodes = r.training_episodes - *change_after;
      r.detect_steps = steps_after_change + trainer.adaptation().first_in_episode().step + 1;
    }
  }
  steps_after_change += after_change ? steps : 0;
}

template <class F>
bool call_on_episode(F& on_episode, const SessionEvent& event) {
  if constexpr (std::is_same_v<std::invoke_result_t<F&, const SessionEvent&>, bool>) {
    return on_episode(event);
  } else {
    on_episode(event);
    return true;
  }
}
}  // namespace detail

/// The callback that watches no episode.
struct IgnoreEpisodes {
  void operator()(const SessionEvent& /*event*/) const noexcept {}
};

/// Runs the protocol on `trainer` (a Trainer or anything with its run_episode,
/// training_episodes and passes_in_a_row): `on_episode(const SessionEvent&)` sees every episode,
/// also one that ends the session, and may return false to stop; `on_step(const StepEvent&)` sees
/// every step. `record` is the reused buffer: no allocation per episode or step.
template <class TrainerT, QRECOVER_CONCEPT(RobotIO) Robot, class PathT,
          class OnEpisode = IgnoreEpisodes, class OnStep = IgnoreSteps>
SessionResult run_session(TrainerT& trainer, Robot& robot, const PathT& path,
                          const SessionParams& params, EpisodeRecord& record,
                          OnEpisode&& on_episode = {}, OnStep&& on_step = {}) {
  static_assert(check_robot_io<Robot>());  // C++17: one message per missing member
  params.validate();
  SessionResult result;
  std::size_t refusals = 0;
  std::size_t steps_after_change = 0;
  bool reopened = false;  // SessionParams::reopen_at_change, once
  if constexpr (!detail::has_adaptation_v<TrainerT>) {
    require_parameter(!params.reopen_at_change, "SessionParams.reopen_at_change",
                      params.reopen_at_change, "needs a trainer with reopen_learning()");
  }

  // Runs one episode; false when the session must end (result.end says why).
  const auto episode = [&](EpisodeMode mode, EpisodeRole role) -> bool {
    for (;;) {
      result.episode_detections = 0;
      result.episode_detection.reset();
      std::size_t detections_before = 0;
      if constexpr (detail::has_adaptation_v<TrainerT>) {
        detections_before = trainer.adaptation().detections();
        if (params.reopen_at_change && !reopened && mode == EpisodeMode::train &&
            result.training_episodes == *params.damage_change_after) {
          trainer.reopen_learning();
          reopened = true;
        }
      }
      trainer.run_episode(robot, path, mode, record, on_step);
      const EpisodeSummary& s = record.summary;
      const bool refused = s.end == EpisodeEnd::aborted && s.abort_reason == AbortReason::refused;
      if (refused && refusals < params.retries_after_refusal) {
        ++refusals;
        if (!detail::call_on_episode(on_episode, SessionEvent{record, role, result})) {
          result.end = SessionEnd::stopped;
          return false;
        }
        continue;
      }
      refusals = 0;
      detail::count_excursion(result, s);
      if (detail::ends_session(s)) {
        result.end = SessionEnd::robot_gone;
        detail::call_on_episode(on_episode, SessionEvent{record, role, result});
        return false;
      }
      if (mode == EpisodeMode::train) {
        ++result.training_episodes;
        detail::count_detections(result, trainer, detections_before, s.steps,
                                 params.damage_change_after, steps_after_change);
      } else {
        detail::count_evaluation(result, s, trainer.training_episodes(), result.training_episodes,
                                 params.damage_change_after);
      }
      if (!detail::call_on_episode(on_episode, SessionEvent{record, role, result})) {
        result.end = SessionEnd::stopped;
        return false;
      }
      if (mode == EpisodeMode::evaluate && params.stop_after_passes > 0 &&
          trainer.passes_in_a_row() >= params.stop_after_passes) {
        result.end = SessionEnd::learned;
        return false;
      }
      return true;
    }
  };

  if (params.evaluate_only) {
    for (std::size_t i = 0; i < params.episodes; ++i) {
      if (!episode(EpisodeMode::evaluate, EpisodeRole::scheduled_evaluation)) {
        return result;
      }
    }
    return result;
  }
  if (params.evaluate_first && !episode(EpisodeMode::evaluate, EpisodeRole::first_evaluation)) {
    return result;
  }
  for (std::size_t i = 0; i < params.episodes; ++i) {
    if (!episode(EpisodeMode::train, EpisodeRole::training)) {
      return result;
    }
    const bool due = params.eval_every > 0 && trainer.training_episodes() % params.eval_every == 0;
    const bool last = i + 1 == params.episodes;
    if (due || (last && params.evaluate_last)) {
      if (!episode(EpisodeMode::evaluate,
                   due ? EpisodeRole::scheduled_evaluation : EpisodeRole::last_evaluation)) {
        return result;
      }
    }
  }
  return result;
}

/// Same, with its own record buffer.
template <class TrainerT, QRECOVER_CONCEPT(RobotIO) Robot, class PathT,
          class OnEpisode = IgnoreEpisodes, class OnStep = IgnoreSteps>
SessionResult run_session(TrainerT& trainer, Robot& robot, const PathT& path,
                          const SessionParams& params, OnEpisode&& on_episode = {},
                          OnStep&& on_step = {}) {
  EpisodeRecord record;
  return run_session(trainer, robot, path, params, record, std::forward<OnEpisode>(on_episode),
                     std::forward<OnStep>(on_step));
}

}  // namespace qrecover
