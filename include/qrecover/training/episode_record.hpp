// What one episode did: a summary computed on the fly and, optionally, every step.
#pragma once

#include "qrecover/action/velocity_command.hpp"
#include "qrecover/enum_names.hpp"
#include "qrecover/error.hpp"
#include "qrecover/geometry/pose.hpp"
#include "qrecover/robot/episode_start.hpp"
#include "qrecover/state/observation.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace qrecover {

/// How an episode ended (Gymnasium's convention plus "aborted").
enum class EpisodeEnd {
  terminated,  ///< reached the episode length: the goal; no bootstrap beyond it
  truncated,   ///< hit the step cap: the last transition still bootstraps
  aborted,     ///< shutdown, the robot refused to start, or its pose stayed stale too long
};

inline constexpr KindName<EpisodeEnd> episode_end_names[] = {{EpisodeEnd::terminated, "terminated"},
                                                             {EpisodeEnd::truncated, "truncated"},
                                                             {EpisodeEnd::aborted, "aborted"}};
inline constexpr const auto& names_of(EpisodeEnd /*tag*/) noexcept { return episode_end_names; }
inline const char* to_string(EpisodeEnd end) noexcept { return kind_name(end); }

/// Why an episode was aborted. Refusal and shutdown mean the robot is gone: a session stops.
enum class AbortReason {
  none,        ///< not aborted
  refused,     ///< begin_episode() returned false
  shutdown,    ///< wait_for_tick() returned false
  stale_pose,  ///< no usable pose for more than TrainerParams::max_stale_ticks ticks in a row
};

inline constexpr KindName<AbortReason> abort_reason_names[] = {
    {AbortReason::none, "none"},
    {AbortReason::refused, "refused"},
    {AbortReason::shutdown, "shutdown"},
    {AbortReason::stale_pose, "stale_pose"}};
inline constexpr const auto& names_of(AbortReason /*tag*/) noexcept { return abort_reason_names; }
inline const char* to_string(AbortReason reason) noexcept { return kind_name(reason); }

struct EpisodeSummary;

/// When an evaluation counts as having driven the path: it reached the end, and over the last
/// `window_m` metres the cross-track error stayed below `tolerance_m` with no help from the lane
/// (the learned policy drove, not the shield).
struct PassCriterion {
  double window_m = 3.0;
  double tolerance_m = 0.05;

  /// The rule itself, for the trainer and any controller judged alike (CrossTrackStats::write).
  bool met_by(const EpisodeSummary& s) const noexcept;

  void validate() const {
    require_parameter(std::isfinite(window_m) && window_m > 0.0, "PassCriterion.window_m", window_m,
                      "must be > 0");
    require_parameter(std::isfinite(tolerance_m) && tolerance_m > 0.0, "PassCriterion.tolerance_m",
                      tolerance_m, "must be > 0");
  }
};

/// One control step: the decision taken in `state` and what the robot reported after it.
struct StepRecord {
  std::size_t step = 0;
  Pose2D pose;            ///< after the step
  std::size_t state = 0;  ///< state the action was chosen in
  std::size_t action = 0;
  double reward = 0.0;
  double cross_track = 0.0;     ///< m, after the step
  double combined_angle = 0.0;  ///< rad, after the step
  double progress = 0.0;        ///< m, after the step
  bool guarded = false;         ///< forced by the recovery guard
  bool shielded = false;        ///< the lane replaced the chosen action (LaneShield)
  bool learned = false;         ///< the table was updated at this step (see StepEvent::reward)
};

/// What one step computed, as the trainer's per-step observer sees it. The references live
/// for the duration of the call only.
struct StepEvent {
  std::size_t step = 0;
  EpisodeMode mode = EpisodeMode::train;
  const Observation& observation;  ///< what the decision was made on
  EncodedState state;              ///< its state and combined-angle bin
  std::size_t action = 0;
  const VelocityCommand& command;  ///< what was sent for `action`
  const Observation& next;         ///< after the tick
  EncodedState next_state;
  /// The reward of this step's decision; with TrainerParams::delay_reward and latency, that of
  /// the decision whose command this step's measurement shows (0 before the first).
  double reward = 0.0;
  double td_error = 0.0;  ///< of the update made at this step; 0 when nothing was learnt
  bool guarded = false;   ///< forced by the recovery guard
  bool shielded = false;  ///< the lane replaced the chosen action (LaneShield)
  bool learned = false;   ///< the table was updated at this step
  bool terminated = false;
};

/// The observer that watches nothing (the default: compiled away).
struct IgnoreSteps {
  void operator()(const StepEvent& /*event*/) const noexcept {}
};

struct EpisodeSummary {
  std::size_t index = 0;  ///< episodes started by this trainer before this one
  std::size_t training_episodes_before = 0;
  EpisodeMode mode = EpisodeMode::train;
  EpisodeEnd end = EpisodeEnd::aborted;
  AbortReason abort_reason = AbortReason::none;  ///< set when end == aborted
  Pose2D start_pose;
  std::size_t steps = 0;
  std::size_t guarded_steps = 0;
  std::size_t shielded_steps = 0;  ///< the lane replaced the chosen action
  std::size_t learned_steps = 0;
  std::size_t stale_ticks = 0;  ///< ticks without a usable pose (robot stopped)
  double progress_m = 0.0;
  double total_reward = 0.0;
  double rms_cross_track_m = 0.0;         ///< over all steps
  double max_abs_cross_track_m = 0.0;     ///< over all steps: how far the robot left the path
  double window_rms_cross_track_m = 0.0;  ///< over the pass window
  double window_max_abs_cross_track_m = 0.0;
  std::size_t window_steps = 0;
  std::size_t window_shielded_steps = 0;  ///< the lane's replacements in the pass window
  bool passed = false;                    ///< see PassCriterion
};

/// The RMS cross-track an evaluation is judged by (docs/metrics.md): over the pass window, or
/// over the whole episode when the robot never got there.
inline double evaluation_rms_m(const EpisodeSummary& s) noexcept {
  return s.window_steps > 0 ? s.window_rms_cross_track_m : s.rms_cross_track_m;
}

inline bool PassCriterion::met_by(const EpisodeSummary& s) const noexcept {
  return s.end == EpisodeEnd::terminated && s.window_steps > 0 &&
         s.window_max_abs_cross_track_m < tolerance_m && s.window_shielded_steps == 0;
}

struct EpisodeRecord {
  EpisodeSummary summary;
  std::vector<StepRecord> steps;  ///< empty unless TrainerParams::record_steps
};

/// Running cross-track statistics of an episode, without storing its steps, and its verdict
/// (the trainer and any controller judged by the same PassCriterion, e.g. the simulator's PI
/// baseline).
class CrossTrackStats {
public:
  /// A new episode judged by `pass`, whose goal is `goal_m` along the path.
  void reset(const PassCriterion& pass, double goal_m) noexcept {
    *this = CrossTrackStats{};
    pass_ = pass;
    window_start_ = goal_m - pass.window_m;
  }
  /// A step ended `cross_track` off the path at `progress`; `shielded`: the lane chose its action.
  void add(double cross_track, double progress, bool shielded = false) noexcept {
    const double sq = cross_track * cross_track;
    const double a = std::fabs(cross_track);
    sum_sq_ += sq;
    ++count_;
    max_ = a > max_ ? a : max_;
    if (progress >= window_start_) {
      window_sum_sq_ += sq;
      ++window_count_;
      window_max_ = a > window_max_ ? a : window_max_;
      window_shielded_ += shielded ? 1U : 0U;
    }
  }
  /// Once `s.end` is set: the statistics, and whether the episode passed.
  void write(EpisodeSummary& s) const noexcept {
    s.rms_cross_track_m = count_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(count_)) : 0.0;
    s.window_rms_cross_track_m =
        window_count_ > 0 ? std::sqrt(window_sum_sq_ / static_cast<double>(window_count_)) : 0.0;
    s.max_abs_cross_track_m = max_;
    s.window_max_abs_cross_track_m = window_max_;
    s.window_steps = window_count_;
    s.window_shielded_steps = window_shielded_;
    s.passed = pass_.met_by(s);
  }

private:
  PassCriterion pass_;
  double window_start_ = 0.0;
  double sum_sq_ = 0.0;
  double window_sum_sq_ = 0.0;
  double max_ = 0.0;
  double window_max_ = 0.0;
  std::size_t count_ = 0;
  std::size_t window_count_ = 0;
  std::size_t window_shielded_ = 0;
};

}  // namespace qrecover
