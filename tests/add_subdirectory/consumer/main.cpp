// A project that builds qrecover as a subdirectory: the seed's optimised trainer learns to
// drive a straight line on a cart whose turn rate is off by a constant +12 deg/s. Every header
// is included, so the strict warnings of CMakeLists.txt see them all.
#include "every_header.hpp"

#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/geometry/pose.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover/version.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

namespace {

class DriftingCart {
public:
  std::optional<qrecover::Pose2D> pose() const { return pose_; }
  void command(const qrecover::VelocityCommand& c) { command_ = c; }
  bool wait_for_tick() {
    constexpr double dt = 0.2;
    const double turn = command_.angular + qrecover::deg_to_rad(12.0);
    // Heading at the middle of the tick: a second-order step of the unicycle.
    const double heading = pose_.yaw + 0.5 * turn * dt;
    pose_.x += command_.linear * dt * std::cos(heading);
    pose_.y += command_.linear * dt * std::sin(heading);
    pose_.yaw = qrecover::wrap_angle(pose_.yaw + turn * dt);
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) {
    pose_ = {};
    command_ = {};
    return true;
  }

private:
  qrecover::Pose2D pose_{};
  qrecover::VelocityCommand command_{};
};

}  // namespace

int main() {
  static_assert(qrecover::is_robot_io_v<DriftingCart>);
  auto trainer = qrecover::presets::optimized_trainer(3);
  DriftingCart cart;
  qrecover::SessionParams session;
  session.episodes = 6;
  session.eval_every = 3;
  const auto result = qrecover::run_session(trainer, cart, qrecover::StraightLine::from_pose({}),
                                            session, [](const qrecover::SessionEvent&) {});
  std::printf("qrecover %s as a subdirectory: %zu training episodes, %zu evaluations\n",
              qrecover::version_string, result.training_episodes, result.evaluations);
  const bool ok = !result.aborted() && result.training_episodes == 6 && result.evaluations == 2;
  return ok ? 0 : 1;
}
