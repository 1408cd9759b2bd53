// Must NOT compile: the robot has no begin_episode(), so run_session cannot start an episode;
// the error is reported at this call, naming the missing member, under C++17 and C++20 alike.
#include <qrecover/qrecover.hpp>

#include <optional>

namespace {
struct RobotWithoutBeginEpisode {
  std::optional<qrecover::Pose2D> pose() const { return qrecover::Pose2D{}; }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() { return true; }
};
}  // namespace

void train_once() {
  auto trainer = qrecover::presets::optimized_trainer(1);
  RobotWithoutBeginEpisode robot;
  qrecover::run_session(trainer, robot, qrecover::StraightLine::from_pose({}),
                        qrecover::SessionParams{});
}
