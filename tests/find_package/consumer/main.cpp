// A project that uses the installed qrecover: one seed trainer learns on a toy robot.
#include <qrecover/qrecover.hpp>

#include <cstdio>
#include <optional>

namespace {
// Drives exactly as commanded, plus a constant turn-rate bias.
struct ToyRobot {
  qrecover::Pose2D pose_{};
  qrecover::VelocityCommand cmd_{};
  std::optional<qrecover::Pose2D> pose() const { return pose_; }
  void command(const qrecover::VelocityCommand& c) { cmd_ = c; }
  bool wait_for_tick() {
    const double dt = 0.2;
    const double w = cmd_.angular + qrecover::deg_to_rad(-10.0);
    pose_.x += cmd_.linear * dt * std::cos(pose_.yaw + 0.5 * w * dt);
    pose_.y += cmd_.linear * dt * std::sin(pose_.yaw + 0.5 * w * dt);
    pose_.yaw = qrecover::wrap_angle(pose_.yaw + w * dt);
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) {
    pose_ = {};
    return true;
  }
};
}  // namespace

int main() {
#if defined(__cpp_concepts) && __cpp_concepts >= 201907L
  static_assert(qrecover::RobotIO<ToyRobot>);
#endif
  static_assert(qrecover::is_robot_io_v<ToyRobot>);
  auto trainer = qrecover::presets::optimized_trainer(7);
  ToyRobot robot;
  const auto line = qrecover::StraightLine::from_pose({});
  qrecover::SessionParams session;
  session.episodes = 10;
  const auto result =
      qrecover::run_session(trainer, robot, line, session, [](const qrecover::SessionEvent&) {});
  std::printf("qrecover %s: %zu training episodes, %zu evaluations\n", qrecover::version_string,
              result.training_episodes, result.evaluations);
  return result.training_episodes == 10 ? 0 : 1;
}
