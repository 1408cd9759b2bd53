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

template <class TrainerT>
qrecover::io::TableMeta meta_of(const TrainerT& trainer) {
  qrecover::io::TableMeta meta;
  meta.config_name = "optimized";
  meta.state_count = trainer.table().states();
  meta.action_count = trainer.table().actions();
  const auto& edges = trainer.encoder().binner().edges();
  meta.bin_edges_rad.assign(edges.begin(), edges.end());
  const auto& commands = trainer.actions().commands();
  meta.actions.assign(commands.begin(), commands.end());
  meta.hyperparameters = {{"seed", "7"}};
  meta.training_episodes = trainer.training_episodes();
  return meta;
}

/// Saves the trainer's table, loads it into a fresh trainer; true if both tables are equal.
template <class TrainerT>
bool round_trip(const TrainerT& trainer) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("qrecover-consumer-" + std::to_string(__cplusplus) + ".qtable");
  qrecover::io::save_table(file, meta_of(trainer), trainer.table());
  const qrecover::io::LoadedTable loaded = qrecover::io::load_table(file);
  auto resumed = qrecover::presets::optimized_trainer(8);
  qrecover::io::require_compatible(loaded.meta, meta_of(resumed), file);
  qrecover::io::copy_table(loaded.table, resumed.table());
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  return loaded.meta.training_episodes == trainer.training_episodes() &&
         resumed.table().values() == trainer.table().values() &&
         resumed.table().visit_counts() == trainer.table().visit_counts() &&
         trainer.table().total_visits() > 0;
}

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
  const bool same = round_trip(trainer);
  std::printf("save -> load round trip: %s\n", same ? "identical" : "DIFFERENT");
  return result.training_episodes == 10 && same ? 0 : 1;
}
