// Must NOT compile: the robot lacks wait_for_tick(). The test checks that the compiler's
// message says which member is missing, in words a user can act on.
#include <qrecover/qrecover.hpp>

#include <optional>

namespace {
struct RobotWithoutTick {
  std::optional<qrecover::Pose2D> pose() const { return qrecover::Pose2D{}; }
  void command(const qrecover::VelocityCommand&) {}
  bool begin_episode(const qrecover::EpisodeStart&) { return true; }
};
}  // namespace

void train_once() {
  auto trainer = qrecover::presets::optimized_trainer();
  RobotWithoutTick robot;
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, qrecover::StraightLine::from_pose({}), qrecover::EpisodeMode::train,
                      record);
}
