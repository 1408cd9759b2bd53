// The smallest complete use of qrecover: plug a robot into the seed's optimised trainer and
// watch it learn. The "robot" here is a unicycle whose turn rate is off by a fixed bias.
//
//   qrecover-quickstart [bias_deg_s] [seed]
#include <qrecover/qrecover.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>

namespace {

// A RobotIO: everything the trainer needs from a robot.
class BiasedUnicycle {
public:
  explicit BiasedUnicycle(double bias_rad_s) : bias_rad_s_(bias_rad_s) {}

  std::optional<qrecover::Pose2D> pose() const { return pose_; }
  void command(const qrecover::VelocityCommand& cmd) { cmd_ = cmd; }
  bool wait_for_tick() {
    const double w = cmd_.angular + bias_rad_s_;
    const double yaw_mid = pose_.yaw + 0.5 * w * period_s_;
    pose_.x += cmd_.linear * period_s_ * std::cos(yaw_mid);
    pose_.y += cmd_.linear * period_s_ * std::sin(yaw_mid);
    pose_.yaw = qrecover::wrap_angle(pose_.yaw + w * period_s_);
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) {
    pose_ = {};  // back to the start of the line, heading along it
    return true;
  }

private:
  double bias_rad_s_;
  double period_s_ = 0.2;
  qrecover::Pose2D pose_{};
  qrecover::VelocityCommand cmd_{};
};

}  // namespace

int main(int argc, char** argv) {
  try {
    const double bias_deg_s = argc > 1 ? std::stod(argv[1]) : -10.0;
    const auto seed = argc > 2 ? std::stoull(argv[2]) : 1ULL;

    auto trainer = qrecover::presets::optimized_trainer(seed);
    BiasedUnicycle robot(qrecover::deg_to_rad(bias_deg_s));
    const auto path = qrecover::StraightLine::from_pose({});

    qrecover::SessionParams session;
    session.episodes = 20;
    session.eval_every = 2;
    fmt::print("qrecover {}: optimized trainer, bias {} deg/s, seed {}\n", qrecover::version_string,
               bias_deg_s, seed);
    const auto result = qrecover::run_session(
        trainer, robot, path, session, [](const qrecover::SessionEvent& event) {
          const auto& s = event.record.summary;
          fmt::print(
              "{:>3} {:<8} {:>3} steps  rms {:6.1f} mm  max(last 3 m) {:6.1f} mm  {}\n",
              s.training_episodes_before + (s.mode == qrecover::EpisodeMode::train ? 1 : 0),
              qrecover::to_string(s.mode), s.steps, 1000.0 * s.rms_cross_track_m,
              1000.0 * s.window_max_abs_cross_track_m,
              s.mode == qrecover::EpisodeMode::evaluate ? (s.passed ? "passed" : "failed") : "");
        });
    if (result.episodes_to_learn) {
      fmt::print("learned after {} training episodes; {} later evaluations failed\n",
                 *result.episodes_to_learn, result.failed_after_learning);
      return EXIT_SUCCESS;
    }
    fmt::print("did not learn within {} training episodes\n", result.training_episodes);
    return EXIT_FAILURE;
  } catch (const std::exception& e) {
    fmt::print(stderr, "qrecover-quickstart: {}\n", e.what());
    return EXIT_FAILURE;
  }
}
