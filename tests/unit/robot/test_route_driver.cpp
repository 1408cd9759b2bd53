// RouteDriver on a robot that is only a RobotIO (no truth, no continue_episode: a real base):
// the laps of a closed route follow one another on the robot's own begin_episode only once,
// a corner's error is measured on the reported pose, and a robot that stops ticking during a
// corner's turn ends the episode there.
#include "support/qrecover_test/straight_on.hpp"

#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/named_routes.hpp>
#include <qrecover/robot/robot_io.hpp>
#include <qrecover/robot/route_driver.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <optional>

using qrecover::EpisodeEnd;
using qrecover::EpisodeMode;
using qrecover::EpisodeRecord;
using qrecover::EpisodeStart;
using qrecover::Pose2D;
using qrecover::Route;
using qrecover::RouteDriver;
using qrecover::RouteDriverParams;
using qrecover::VelocityCommand;

namespace {

constexpr double period_s = 0.2;

/// A unicycle that does exactly what it is told, one period after it is told, and stops
/// ticking after `ticks_left` ticks.
struct ExactRobot {
  Pose2D pose_now{};
  VelocityCommand held{};
  std::size_t resets = 0;
  std::size_t ticks_left = 1000000;

  std::size_t ticks = 0;
  std::size_t blind_from = 0, blind_to = 0;  ///< no pose for ticks in [blind_from, blind_to)

  std::optional<Pose2D> pose() const {
    if (ticks >= blind_from && ticks < blind_to) {
      return std::nullopt;
    }
    return pose_now;
  }
  void command(const VelocityCommand& c) { held = c; }
  bool wait_for_tick() {
    if (ticks_left == 0) {
      return false;
    }
    --ticks_left;
    ++ticks;
    const double yaw = pose_now.yaw + 0.5 * held.angular * period_s;
    pose_now.x += held.linear * period_s * std::cos(yaw);
    pose_now.y += held.linear * period_s * std::sin(yaw);
    pose_now.yaw = qrecover::wrap_angle(pose_now.yaw + held.angular * period_s);
    return true;
  }
  bool begin_episode(const EpisodeStart& /*start*/) {
    ++resets;
    return true;
  }
};

static_assert(qrecover::check_robot_io<RouteDriver<ExactRobot>>());

RouteDriverParams timed() {
  RouteDriverParams p;
  p.turn.period_s = period_s;
  p.turn.latency_s = 0.0;
  // A straight-on table does not correct a heading: 0.1 degree off drifts 7 mm over a side.
  p.turn.tolerance_rad = qrecover::deg_to_rad(0.1);
  return p;
}

}  // namespace

TEST_CASE(
    "RouteDriver: a plain RobotIO drives the square's laps reset-free, corners measured on "
    "its pose") {
  const Route square = qrecover::named_route("square");
  ExactRobot robot;
  robot.pose_now = square.start_pose();
  RouteDriver<ExactRobot> driver(robot, square, timed());
  auto trainer = qrecover_test::straight_on_trainer(square.length());
  for (int lap = 0; lap < 2; ++lap) {
    EpisodeRecord record;
    trainer.run_episode(driver, driver.path(), EpisodeMode::evaluate, record);
    REQUIRE(record.summary.end == EpisodeEnd::terminated);
    CHECK(record.summary.max_abs_cross_track_m < 0.01);
    CHECK(driver.in_motion() == (lap > 0));
  }
  CHECK(robot.resets == 1);  // the first lap only: the robot's begin_episode is its reset
  // Four corners a lap; the last lap's fourth is turned as the next lap begins.
  CHECK(driver.corners().corners >= 7);
  CHECK(driver.corners().position_m < 0.01);
  CHECK(driver.corners().heading_rad < qrecover::deg_to_rad(0.1));
  CHECK(driver.turns_timed_out() == 0);
}

TEST_CASE("RouteDriver: a robot that stops ticking in a corner's turn ends the episode there") {
  const Route square = qrecover::named_route("square");
  ExactRobot robot;
  robot.pose_now = square.start_pose();
  // 4 m at 0.2 m/s is 100 ticks to the first corner; the turn takes more than 5.
  robot.ticks_left = 105;
  RouteDriver<ExactRobot> driver(robot, square, timed());
  auto trainer = qrecover_test::straight_on_trainer(square.length());
  EpisodeRecord record;
  trainer.run_episode(driver, driver.path(), EpisodeMode::evaluate, record);
  CHECK(record.summary.end == EpisodeEnd::aborted);
  CHECK(driver.corners().corners == 0);
  CHECK(robot.held.linear == 0.0);  // the trainer's stop on the way out
  CHECK(robot.held.angular == 0.0);
}

TEST_CASE("RouteDriver: a pose lost in a corner's turn goes to the trainer and the turn resumes") {
  const Route square = qrecover::named_route("square");
  // 4 m at 0.2 m/s: the first corner's turn starts at about tick 101 and takes more than 7.
  const auto run = [&](std::size_t blind_ticks, EpisodeRecord& first, EpisodeRecord& next) {
    ExactRobot robot;
    robot.pose_now = square.start_pose();
    robot.blind_from = 104;
    robot.blind_to = 104 + blind_ticks;
    RouteDriver<ExactRobot> driver(robot, square, timed());
    auto trainer = qrecover_test::straight_on_trainer(square.length());
    trainer.run_episode(driver, driver.path(), EpisodeMode::evaluate, first);
    trainer.run_episode(driver, driver.path(), EpisodeMode::evaluate, next);
    return driver.corners();
  };
  SECTION(
      "a few ticks: the trainer counts them stale, the turn starts again and ends on the "
      "corner") {
    EpisodeRecord first;
    EpisodeRecord next;
    const qrecover::CornerError c = run(3, first, next);
    CHECK(first.summary.end == EpisodeEnd::terminated);
    CHECK(first.summary.stale_ticks == 4);  // the 3 blind ones (not swallowed) and the gap after
    CHECK(c.corners >= 7);
    CHECK(c.position_m < 0.01);
    CHECK(c.heading_rad < qrecover::deg_to_rad(0.1));
  }
  SECTION("too many: the trainer ends the episode; the next one turns at the corner first") {
    EpisodeRecord first;
    EpisodeRecord next;
    const qrecover::CornerError c = run(8, first, next);  // the trainer allows 5
    CHECK(first.summary.end == EpisodeEnd::aborted);
    CHECK(next.summary.end == EpisodeEnd::terminated);
    CHECK(next.summary.max_abs_cross_track_m < 0.01);
    CHECK(c.corners >= 4);
    CHECK(c.position_m < 0.01);
    CHECK(c.heading_rad < qrecover::deg_to_rad(0.1));
  }
}

TEST_CASE("RouteDriverParams are checked naming the field") {
  RouteDriverParams p = timed();
  p.evaluation_laps = 0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("RouteDriverParams.evaluation_laps = 0"));
  p = timed();
  p.turn.period_s = 0.0;
  const Route square = qrecover::named_route("square");
  ExactRobot robot;
  CHECK_THROWS_WITH((RouteDriver<ExactRobot>(robot, square, p)),
                    Catch::Contains("TurnInPlaceParams.period_s"));
}
