// A project that uses the installed qrecover as a new user would: the best learner, by its
// named type, trains on a toy robot that acts one period late and saves itself; a second part,
// from the file alone, restores it and drives with act().
#include <qrecover/io.hpp>
#include <qrecover/qrecover.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

namespace {
// Drives as commanded one period late, plus a constant turn-rate bias.
struct ToyRobot {
  qrecover::Pose2D pose_{};
  qrecover::VelocityCommand acting_{};
  qrecover::VelocityCommand next_{};
  std::optional<qrecover::Pose2D> pose() const { return pose_; }
  void command(const qrecover::VelocityCommand& c) { next_ = c; }
  bool wait_for_tick() {
    const double dt = 0.2;
    const double w = acting_.angular + qrecover::deg_to_rad(-10.0);
    pose_.x += acting_.linear * dt * std::cos(pose_.yaw + 0.5 * w * dt);
    pose_.y += acting_.linear * dt * std::sin(pose_.yaw + 0.5 * w * dt);
    pose_.yaw = qrecover::wrap_angle(pose_.yaw + w * dt);
    acting_ = next_;
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) {
    *this = ToyRobot{};
    return true;
  }
};

/// The first program: train the best learner and save it.
qrecover::presets::BestTrainer train_and_save(const std::filesystem::path& file) {
  const auto config = qrecover::presets::best(/*latency_s=*/0.2);
  auto trainer = qrecover::presets::best_trainer(config, /*random_seed=*/7);
  ToyRobot robot;
  qrecover::SessionParams session;
  session.episodes = 10;
  qrecover::run_session(trainer, robot, qrecover::StraightLine::from_pose({}), session);
  qrecover::io::save_learner(file, config, trainer);
  return trainer;
}

}  // namespace

int main() {
#if QRECOVER_HAS_CONCEPTS
  static_assert(qrecover::RobotIO<ToyRobot>);
#endif
  static_assert(qrecover::is_robot_io_v<ToyRobot>);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("qrecover-consumer-" + std::to_string(__cplusplus) + ".qtable");
  const qrecover::presets::BestTrainer trained = train_and_save(file);

  // The second program: the file alone, then act() every period.
  auto learner = qrecover::io::load_learner<qrecover::presets::BestTrainer>(file);
  // Before acting: act() goes on learning the trim, as an evaluation does.
  const bool same = learner.notes.empty() && learner.config.latency_s == 0.2 &&
                    learner.trainer.table().values() == trained.table().values() &&
                    learner.trainer.trim().rate_rad_s() == trained.trim().rate_rad_s() &&
                    trained.table().total_visits() > 0;
  learner.trainer.begin_acting();
  ToyRobot robot;
  const auto line = qrecover::StraightLine::from_pose({});
  double worst_m = 0.0;
  for (int tick = 0; tick < 100; ++tick) {
    robot.command(learner.trainer.act(*robot.pose(), line));
    robot.wait_for_tick();
    worst_m = std::fmax(worst_m, std::fabs(line.project(*robot.pose()).cross_track));
  }
  std::error_code ignored;
  std::filesystem::remove(file, ignored);

  std::printf(
      "qrecover %s: best, %zu training episodes; from the file alone: %s, worst "
      "cross-track over 100 ticks of act() %.3f m\n",
      qrecover::version_string, trained.training_episodes(), same ? "identical" : "DIFFERENT",
      worst_m);
  return trained.training_episodes() == 10 && same && worst_m < 0.05 ? 0 : 1;
}
