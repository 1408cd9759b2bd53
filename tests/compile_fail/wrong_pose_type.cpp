// Must NOT compile: pose() returns a bare pair instead of std::optional<Pose2D>.
#include <qrecover/qrecover.hpp>

#include <utility>

namespace {
struct RobotWithPairPose {
  std::pair<double, double> pose() const { return {0.0, 0.0}; }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const qrecover::EpisodeStart&) { return true; }
};
}  // namespace

void train_once() {
  auto trainer = qrecover::presets::basic_trainer();
  RobotWithPairPose robot;
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, qrecover::StraightLine::from_pose({}), qrecover::EpisodeMode::train,
                      record);
}
