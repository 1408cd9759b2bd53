// A project that uses the installed qrecover: one seed trainer learns on a toy robot, saves its
// table, loads it back into a fresh trainer and checks that nothing changed on the way.
#include <qrecover/io.hpp>
#include <qrecover/qrecover.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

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

/// Saves the trainer, restores it into a fresh one in one call each; true if nothing changed.
template <class TrainerT>
bool round_trip(const TrainerT& trainer) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("qrecover-consumer-" + std::to_string(__cplusplus) + ".qtable");
  const qrecover::LearnerConfig config = qrecover::presets::optimized();
  qrecover::io::save_learner(file, config, trainer);
  auto resumed = qrecover::presets::optimized_trainer(8);
  const auto restored = qrecover::io::load_learner(file, config, resumed);
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  return restored && restored->notes.empty() &&
         resumed.training_episodes() == trainer.training_episodes() &&
         resumed.table().values() == trainer.table().values() &&
         resumed.table().visit_counts() == trainer.table().visit_counts() &&
         trainer.table().total_visits() > 0;
}

}  // namespace

int main() {
#if QRECOVER_HAS_CONCEPTS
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
  const bool same = round_trip(trainer);
  std::printf("save -> load round trip: %s\n", same ? "identical" : "DIFFERENT");
  return result.training_episodes == 10 && same ? 0 : 1;
}
