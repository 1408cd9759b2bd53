// ScriptedRobot: a RobotIO double whose motion ignores the commands. It drives along +x at a
// fixed step per tick; each evaluation episode follows the next entry of a pass/fail script
// (fail: it runs 10 cm beside the line, so it can never pass a 5 cm criterion); training episodes
// run on the line, or beside it as `training_offsets_m` says.
#pragma once

#include <qrecover/action/action_set.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/robot/robot_io.hpp>

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace qrecover_test {

class ScriptedRobot {
public:
  explicit ScriptedRobot(std::vector<bool> evaluation_passes, double step_m = 0.04)
      : script_(std::move(evaluation_passes)), step_m_(step_m) {}

  std::optional<qrecover::Pose2D> pose() const { return pose_; }
  void command(const qrecover::VelocityCommand& cmd) { last_command = cmd; }
  bool wait_for_tick() {
    if (shutdown_in_episode && modes.size() == *shutdown_in_episode + 1 &&
        ticks_in_episode_ == shutdown_at_tick) {
      return false;
    }
    pose_.x += step_m_;
    ++ticks_in_episode_;
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart& start) {
    modes.push_back(start.mode);
    pose_ = qrecover::Pose2D{};
    ticks_in_episode_ = 0;
    if (start.mode == qrecover::EpisodeMode::evaluate) {
      const bool passes = evaluations_ < script_.size() ? script_[evaluations_] : true;
      pose_.y = passes ? 0.0 : 0.10;
      ++evaluations_;
    } else {
      pose_.y = trainings_ < training_offsets_m.size() ? training_offsets_m[trainings_] : 0.0;
      ++trainings_;
    }
    return true;
  }

  std::vector<qrecover::EpisodeMode> modes;  ///< mode of every episode begun, in order
  /// wait_for_tick() returns false at tick `shutdown_at_tick` of the episode with this index
  /// (counting every begin_episode call from 0).
  std::optional<std::size_t> shutdown_in_episode;
  std::size_t shutdown_at_tick = 0;
  qrecover::VelocityCommand last_command{};
  /// How far beside the line (m) each training episode runs, in order; on it past the last.
  std::vector<double> training_offsets_m;

private:
  std::vector<bool> script_;
  double step_m_;
  std::size_t evaluations_ = 0;
  std::size_t trainings_ = 0;
  std::size_t ticks_in_episode_ = 0;
  qrecover::Pose2D pose_{};
};

static_assert(qrecover::is_robot_io_v<ScriptedRobot>);

}  // namespace qrecover_test
