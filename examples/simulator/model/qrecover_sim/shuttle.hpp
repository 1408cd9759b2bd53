// Reset-free training in the simulator: a RobotIO around a SimRobot that, before every leg but
// the first, turns on the spot with the library's TurnInPlace (the damage and the latency
// acting) and hands out the same line reversed, through the foot of where the robot stopped.
#pragma once

#include "qrecover_sim/sim_robot.hpp"

#include <qrecover/geometry/path.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/robot/turn_in_place.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

namespace qrecover::sim {

/// A turn on the spot timed as the simulated robot `p` is: its period and latency.
inline TurnInPlaceParams with_robot_timing(TurnInPlaceParams t, const SimParams& p) {
  t.period_s = p.period_s;
  t.latency_s = p.damage.latency_s;
  return t;
}

class ShuttleRobot {
public:
  /// The turn's period and latency are the simulator's: the owner configures the latency the
  /// robot has.
  ShuttleRobot(SimRobot& robot, TurnInPlaceParams turn)
      : robot_(robot), turn_(with_robot_timing(turn, robot.params())), line_(robot.path()) {}

  // ---- RobotIO ---------------------------------------------------------------------------
  std::optional<Pose2D> pose() const noexcept { return robot_.pose(); }
  void command(const VelocityCommand& cmd) { robot_.command(cmd); }
  bool wait_for_tick() noexcept { return robot_.wait_for_tick(); }

  /// The first leg starts where the robot was placed (SimRobot::begin_episode, the only
  /// placement); every later leg, evaluations too, begins with the turn.
  bool begin_episode(const EpisodeStart& start) {
    if (legs_ == 0) {
      robot_.begin_episode(start);
      line_ = robot_.path();
    } else {
      robot_.continue_episode(start);
      turn_back();
    }
    ++legs_;
    return true;
  }

  // ---- shuttle ------------------------------------------------------------------------------
  /// The line of the current leg, as a Path for the trainer.
  struct CurrentLine {
    const ShuttleRobot* shuttle;
    PathError project(const Pose2D& pose) const noexcept { return shuttle->line_.project(pose); }
    static constexpr double length() noexcept { return StraightLine::length(); }
  };
  CurrentLine path() const noexcept { return {this}; }

  const StraightLine& line() const noexcept { return line_; }
  std::size_t legs() const noexcept { return legs_; }
  std::size_t turns_timed_out() const noexcept { return timed_out_; }
  /// Control periods spent turning, over all turns.
  std::size_t turn_ticks() const noexcept { return turn_ticks_; }
  /// The largest |cross-track| (m, of the reported pose, from the leg's line) over all turns:
  /// a lane bounds the turns too.
  double turn_max_abs_cross_track_m() const noexcept { return turn_reach_m_; }
  const TurnInPlace<>& turn() const noexcept { return turn_; }
  SimRobot& robot() noexcept { return robot_; }

private:
  void turn_back() {
    turn_.begin_held_on(heading_back(line_), line_);
    while (!turn_.done()) {  // from rest to rest: the trainer starts from a robot at rest
      robot_.command(turn_.step(*robot_.pose()));
      tick_turning();
    }
    timed_out_ += turn_.status() == TurnStatus::timed_out ? 1U : 0U;
    line_ = line_back(line_, *robot_.pose());
  }

  void tick_turning() {
    robot_.wait_for_tick();
    ++turn_ticks_;
    if (const std::optional<Pose2D> pose = robot_.pose()) {
      turn_reach_m_ = std::max(turn_reach_m_, std::fabs(line_.project(*pose).cross_track));
    }
  }

  SimRobot& robot_;
  TurnInPlace<> turn_;
  StraightLine line_;
  std::size_t legs_ = 0;
  std::size_t timed_out_ = 0;
  std::size_t turn_ticks_ = 0;
  double turn_reach_m_ = 0.0;
};

static_assert(check_robot_io<ShuttleRobot>());

}  // namespace qrecover::sim
