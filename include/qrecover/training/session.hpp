// The seed's protocol: train, and run a greedy evaluation every N training episodes.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/robot/robot_io.hpp"
#include "qrecover/training/episode_record.hpp"

#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>

namespace qrecover {

struct SessionParams {
  std::size_t training_episodes = 30;  ///< training episodes to run in this session
  std::size_t eval_every = 2;          ///< evaluate after every N training episodes; 0: never
  bool stop_when_passed = false;       ///< end the session at the first passing evaluation

  void validate() const {
    detail::require_parameter(training_episodes >= 1, "SessionParams.training_episodes",
                              training_episodes, "must be >= 1");
  }
};

struct SessionResult {
  std::size_t training_episodes = 0;  ///< run in this session
  std::size_t evaluations = 0;
  std::size_t passed_evaluations = 0;
  /// The trainer's training-episode count at the first passing evaluation.
  std::optional<std::size_t> episodes_to_learn;
  /// Evaluations that failed after the first pass (the seed's "forgetting").
  std::size_t failed_after_learning = 0;
  bool last_evaluation_passed = false;
  /// The robot refused an episode, shut down, or gave no pose at all; or the callback asked to
  /// stop. The episode that ended the session is not counted above.
  bool aborted = false;
};

namespace detail {
/// Nothing more can be run: the robot is gone or never produced a usable pose.
inline bool ends_session(const EpisodeSummary& s) noexcept {
  return s.end == EpisodeEnd::aborted && (s.abort_reason == AbortReason::refused ||
                                          s.abort_reason == AbortReason::shutdown || s.steps == 0);
}
}  // namespace detail

/// Runs the protocol; `on_episode(const EpisodeRecord&)` sees every episode (also the one that
/// ends the session) and may return false to stop. `record` is the reused buffer (no allocation per
/// episode).
template <class TrainerT, class Robot, class PathT, class OnEpisode>
SessionResult run_session(TrainerT& trainer, Robot& robot, const PathT& path,
                          const SessionParams& params, EpisodeRecord& record,
                          OnEpisode&& on_episode) {
  params.validate();
  SessionResult result;
  const auto report = [&]() -> bool {
    if constexpr (std::is_same_v<std::invoke_result_t<OnEpisode&, const EpisodeRecord&>, bool>) {
      return on_episode(record);
    } else {
      on_episode(record);
      return true;
    }
  };
  for (std::size_t i = 0; i < params.training_episodes; ++i) {
    trainer.run_episode(robot, path, EpisodeMode::train, record);
    if (detail::ends_session(record.summary)) {
      report();
      result.aborted = true;
      return result;
    }
    ++result.training_episodes;
    if (!report()) {
      result.aborted = true;
      return result;
    }
    if (params.eval_every == 0 || trainer.training_episodes() % params.eval_every != 0) {
      continue;
    }
    trainer.run_episode(robot, path, EpisodeMode::evaluate, record);
    if (detail::ends_session(record.summary)) {
      report();
      result.aborted = true;
      return result;
    }
    ++result.evaluations;
    const bool passed = record.summary.passed;
    result.last_evaluation_passed = passed;
    if (passed) {
      ++result.passed_evaluations;
      if (!result.episodes_to_learn) {
        result.episodes_to_learn = trainer.training_episodes();
      }
    } else if (result.episodes_to_learn) {
      ++result.failed_after_learning;
    }
    if (!report()) {
      result.aborted = true;
      return result;
    }
    if (passed && params.stop_when_passed) {
      return result;
    }
  }
  return result;
}

/// Same, with its own record buffer.
template <class TrainerT, class Robot, class PathT, class OnEpisode>
SessionResult run_session(TrainerT& trainer, Robot& robot, const PathT& path,
                          const SessionParams& params, OnEpisode&& on_episode) {
  EpisodeRecord record;
  return run_session(trainer, robot, path, params, record, std::forward<OnEpisode>(on_episode));
}

}  // namespace qrecover
