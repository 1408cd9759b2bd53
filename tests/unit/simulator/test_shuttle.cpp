// Reset-free shuttle legs in the simulator: the robot is never put back, turns on the spot with
// the damage acting, and drives the same line reversed; a trainer learns on it.
#include <qrecover/config/presets.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover_sim/shuttle.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

using qrecover::deg_to_rad;
using qrecover::EpisodeMode;
using qrecover::EpisodeStart;
using qrecover::pi;
using qrecover::Pose2D;
using qrecover::TurnInPlaceParams;
using qrecover::wrap_angle;
using qrecover::sim::ShuttleRobot;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

SimParams magni(double bias_deg_s, double ratio) {
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(bias_deg_s);
  p.damage.motor_ratio = ratio;
  p.damage.latency_s = 0.2;
  p.damage.turn_noise_rad_s = deg_to_rad(3.0);
  p.damage.pose_noise_m = 0.005;
  p.robot.acceleration_limits = true;
  p.seed = 7;
  return p;
}

double distance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

TEST_CASE("shuttle: every leg starts where the last ended, turned onto the same line reversed") {
  for (const double bias : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
    for (const double ratio : {0.8, 0.9, 1.0}) {
      CAPTURE(bias, ratio);
      SimRobot robot(magni(bias, ratio));
      ShuttleRobot shuttle(robot, TurnInPlaceParams{});
      Pose2D end{};
      double heading = 0.0;
      for (std::size_t leg = 0; leg < 6; ++leg) {
        CAPTURE(leg);
        const qrecover::StraightLine before = shuttle.line();
        REQUIRE(shuttle.begin_episode(EpisodeStart{leg, EpisodeMode::train}));
        const Pose2D start = robot.true_pose();
        if (leg > 0) {
          // Turned on the spot, not put back 2 m away: it moves at most back onto the line (the
          // turn drives off the offset the leg left) and a few cm along it (the motor ratio).
          const double off = std::fabs(before.project(end).cross_track);
          const double now_off = std::fabs(before.project(start).cross_track);
          INFO("ended " << off << " m off the line, starts " << now_off << " m off, "
                        << distance(start, end) << " m from where it ended");
          CHECK(distance(start, end) < off + 0.05);
          CHECK(now_off < off + 0.01);  // nearer the line, or where it was
          heading = wrap_angle(heading + pi);
          // The same line reversed, through the foot of the robot on the old one.
          CHECK(std::fabs(wrap_angle(shuttle.line().heading() - heading)) < 1e-9);
          const Pose2D seen = *shuttle.pose();
          CHECK(std::fabs(before.project(seen).cross_track +
                          shuttle.line().project(seen).cross_track) < 1e-9);
          CHECK(std::fabs(shuttle.line().project(seen).progress) < 1e-9);
          CHECK(std::fabs(wrap_angle(start.yaw - heading)) < 0.06);
        }
        // A leg: 2 m, the bias roughly cancelled by hand.
        for (int i = 0; i < 50; ++i) {
          shuttle.command({0.2, -deg_to_rad(bias) / ratio});
          shuttle.wait_for_tick();
        }
        shuttle.command(qrecover::stop_command);
        shuttle.wait_for_tick();
        end = robot.true_pose();
        CHECK(robot.ticks() > 50 * (leg + 1));  // never reset: the clock runs on
      }
      CHECK(shuttle.legs() == 6);
      CHECK(shuttle.turns_timed_out() == 0);
    }
  }
}

TEST_CASE("shuttle: the damage change still applies after its training leg, with no reset") {
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(-10.0);
  p.change = qrecover::sim::DamageChange{2, {}};
  p.change->after.bias_rad_s = deg_to_rad(15.0);
  SimRobot robot(p);
  ShuttleRobot shuttle(robot, TurnInPlaceParams{});
  REQUIRE(shuttle.begin_episode(EpisodeStart{0, EpisodeMode::train}));
  REQUIRE(shuttle.begin_episode(EpisodeStart{1, EpisodeMode::evaluate}));
  REQUIRE(shuttle.begin_episode(EpisodeStart{2, EpisodeMode::train}));
  CHECK_FALSE(robot.damage_change_applied());
  REQUIRE(shuttle.begin_episode(EpisodeStart{3, EpisodeMode::train}));
  CHECK(robot.damage_change_applied());
  CHECK(robot.training_episodes_begun() == 3);
  CHECK(shuttle.turns_timed_out() == 0);
}

TEST_CASE("shuttle: best learns on legs back and forth under the Magni's damage") {
  qrecover::LearnerConfig best = qrecover::presets::best();
  best.latency_s = magni(-10.0, 0.9).damage.latency_s;  // as the probe would measure it
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    CAPTURE(seed);
    SimParams p = magni(-10.0, 0.9);
    p.seed = seed;
    SimRobot robot(p);
    ShuttleRobot shuttle(robot, TurnInPlaceParams{});
    qrecover::SessionParams session;
    session.episodes = 10;
    session.eval_every = 1;
    session.stop_after_passes = 1;
    qrecover::with_trainer(best, qrecover::trainer_params(best, {}, seed), [&](auto& trainer) {
      const qrecover::SessionResult r =
          qrecover::run_session(trainer, shuttle, shuttle.path(), session);
      REQUIRE(r.episodes_to_learn.has_value());
      CHECK(*r.episodes_to_learn <= 10);
      CHECK(shuttle.legs() == 2 * *r.episodes_to_learn);  // an evaluation after every leg
    });
    CHECK(shuttle.turns_timed_out() == 0);
  }
}
