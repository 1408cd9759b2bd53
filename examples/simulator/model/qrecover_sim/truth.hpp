// The true line: each episode judged as the session judges it (the same pass rule and window,
// CrossTrackStats), on the simulator's true pose instead of the pose the learner saw.
#pragma once

#include "qrecover_sim/sim_robot.hpp"

#include <qrecover/geometry/path.hpp>
#include <qrecover/training/episode_record.hpp>

#include <algorithm>

namespace qrecover::sim {

/// Holds the path by reference: a route's path (LapPath) remembers where the robot is from its
/// reported poses and projects near that; a copy stays where it was made and measured every lap
/// past its first 3 m against the wrong part of the route (3.9 m off on the rounded square).
/// The path must outlive the track.
template <class PathT>
class TrueTrack {
public:
  /// `goal_m`: the episode length (the pass window is its last pass.window_m metres).
  TrueTrack(const SimRobot& robot, const PathT& path, const PassCriterion& pass, double goal_m)
      : robot_(robot), path_(path), pass_(pass), goal_m_(std::min(goal_m, path.length())) {
    stats_.reset(pass_, goal_m_);
  }

  /// After every control step of an episode; `shielded`: the lane chose its action.
  void step(bool shielded = false) noexcept {
    const PathError e = path_.project(robot_.true_pose());
    stats_.add(e.cross_track, e.progress, shielded);
  }

  /// The episode `reported` just ended: it again with the true pose's statistics and verdict.
  /// The next episode starts.
  EpisodeSummary finish(const EpisodeSummary& reported) noexcept {
    EpisodeSummary truth = reported;
    stats_.write(truth);
    stats_.reset(pass_, goal_m_);
    return truth;
  }

private:
  const SimRobot& robot_;
  const PathT& path_;
  PassCriterion pass_;
  double goal_m_;
  CrossTrackStats stats_;
};

}  // namespace qrecover::sim
