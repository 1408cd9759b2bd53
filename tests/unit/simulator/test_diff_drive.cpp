// Exact arc integration, limits and acceleration ramps of the differential-drive model.
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/sim_drive.hpp"

#include <cmath>

using qrecover::deg_to_rad;
using qrecover::Pose2D;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;
using qrecover_test::drive;

namespace {

double angle_diff(double a, double b) { return qrecover::wrap_angle(a - b); }

}  // namespace

TEST_CASE("a straight command moves exactly v t along the heading") {
  SimParams p;
  p.start = {1.0, -2.0, deg_to_rad(30.0)};
  SimRobot robot(p);
  drive(robot, 0.2, 0.0, 10);  // 2 s
  const Pose2D& t = robot.true_pose();
  CHECK(t.x == Approx(1.0 + 0.4 * std::cos(deg_to_rad(30.0))).margin(1e-14));
  CHECK(t.y == Approx(-2.0 + 0.4 * std::sin(deg_to_rad(30.0))).margin(1e-14));
  CHECK(t.yaw == Approx(deg_to_rad(30.0)).margin(1e-15));
  CHECK(robot.time_s() == Approx(2.0));
  // Undamaged: the odometry is the truth.
  CHECK(robot.pose()->x == t.x);
  CHECK(robot.pose()->y == t.y);
  CHECK(robot.pose()->yaw == t.yaw);
}

TEST_CASE("a quarter turn lands on the hand-computed point of the circle") {
  // v = 0.2 m/s, w = pi/4 rad/s: radius 0.8/pi; after 2 s (10 periods) yaw = pi/2.
  SimParams p;
  SimRobot robot(p);
  const double w = qrecover::pi / 4.0;
  drive(robot, 0.2, w, 10);
  const double radius = 0.2 / w;
  const Pose2D& t = robot.true_pose();
  CHECK(t.x == Approx(radius).margin(1e-13));
  CHECK(t.y == Approx(radius).margin(1e-13));
  CHECK(t.yaw == Approx(qrecover::pi / 2.0).margin(1e-13));
}

TEST_CASE("a clockwise half circle from a rotated start") {
  SimParams p;
  p.start = {0.5, 0.5, qrecover::pi / 2.0};  // heading +y
  SimRobot robot(p);
  const double w = -qrecover::pi / 2.0;  // half circle in 2 s, radius 0.3 / (pi/2)
  drive(robot, 0.3, w, 10);
  const double radius = 0.3 / (qrecover::pi / 2.0);
  const Pose2D& t = robot.true_pose();
  CHECK(t.x == Approx(0.5 + 2.0 * radius).margin(1e-13));
  CHECK(t.y == Approx(0.5).margin(1e-13));
  CHECK(std::fabs(angle_diff(t.yaw, -qrecover::pi / 2.0)) < 1e-13);
}

TEST_CASE("a full circle returns to the start") {
  SimParams p;
  p.start = {2.0, 3.0, 0.7};
  SimRobot robot(p);
  drive(robot, 0.5, qrecover::two_pi / 4.0, 20);  // 4 s
  const Pose2D& t = robot.true_pose();
  CHECK(t.x == Approx(2.0).margin(1e-12));
  CHECK(t.y == Approx(3.0).margin(1e-12));
  CHECK(std::fabs(angle_diff(t.yaw, 0.7)) < 1e-12);
}

TEST_CASE("a tiny turn rate matches the straight-line limit to rounding") {
  SimParams p;
  SimRobot robot(p);
  const double w = 1e-9;
  drive(robot, 0.2, w, 1);
  // Exact: x = (v/w) sin(w dt), y = (v/w)(1 - cos(w dt)) ~ v w dt^2 / 2.
  const Pose2D& t = robot.true_pose();
  CHECK(t.x == Approx(0.04).epsilon(1e-15));
  CHECK(t.y == Approx(0.2 * w * 0.04 / 2.0).epsilon(1e-9));
  CHECK(t.yaw == Approx(w * 0.2).epsilon(1e-15));
}

TEST_CASE("commands and executed velocities are clamped to the Magni's limits") {
  SimParams p;
  SimRobot robot(p);
  robot.command({3.0, -7.0});
  CHECK(robot.held_command().linear == 1.0);
  CHECK(robot.held_command().angular == -2.0);
  robot.wait_for_tick();
  CHECK(robot.true_velocity().linear == 1.0);
  CHECK(robot.true_velocity().angular == -2.0);
  CHECK(robot.true_pose().yaw == Approx(-0.4));

  // A bias cannot push the executed turn rate beyond the limit either.
  SimParams biased;
  biased.damage.bias_rad_s = 0.5;
  SimRobot robot2(biased);
  drive(robot2, -5.0, 1.8, 1);
  CHECK(robot2.true_velocity().linear == -1.0);
  CHECK(robot2.true_velocity().angular == 2.0);
}

TEST_CASE("a non-finite command is refused, naming it") {
  SimRobot robot(SimParams{});
  CHECK_THROWS_WITH(robot.command({std::nan(""), 0.0}),
                    Catch::Contains("SimRobot.command") && Catch::Contains("nan"));
}

TEST_CASE("acceleration limits ramp the speed at 1.1 m/s^2 and the turn rate at 5 rad/s^2") {
  SimParams p;
  p.robot.acceleration_limits = true;

  SECTION("linear") {
    SimRobot robot(p);
    drive(robot, 1.0, 0.0, 1);  // ramps the whole 0.2 s: 0.5 a t^2
    CHECK(robot.true_velocity().linear == Approx(0.22));
    CHECK(robot.true_pose().x == Approx(0.5 * 1.1 * 0.04).epsilon(1e-12));
    drive(robot, 0.3, 0.0, 1);  // 0.22 -> 0.3 in 0.08/1.1 s, then holds
    const double t_ramp = 0.08 / 1.1;
    const double second = 0.22 * t_ramp + 0.5 * 1.1 * t_ramp * t_ramp + 0.3 * (0.2 - t_ramp);
    CHECK(robot.true_velocity().linear == Approx(0.3));
    CHECK(robot.true_pose().x == Approx(0.022 + second).epsilon(1e-12));
    drive(robot, 0.0, 0.0, 1);  // 0.3 -> 0 in 0.3/1.1 s > 0.2 s
    CHECK(robot.true_velocity().linear == Approx(0.3 - 0.22).epsilon(1e-12));
  }

  SECTION("angular: yaw is the exact integral of the ramp") {
    SimRobot robot(p);
    drive(robot, 0.0, 2.0, 1);  // 0 -> 1 rad/s in 0.2 s
    CHECK(robot.true_velocity().angular == Approx(1.0));
    CHECK(robot.true_pose().yaw == Approx(0.1).epsilon(1e-12));
    drive(robot, 0.0, 2.0, 1);  // 1 -> 2 rad/s
    CHECK(robot.true_pose().yaw == Approx(0.4).epsilon(1e-12));
    drive(robot, 0.0, 2.0, 1);  // at the limit
    CHECK(robot.true_pose().yaw == Approx(0.8).epsilon(1e-12));
  }

  SECTION("an arc under ramping stays close to the exact (Fresnel) path") {
    // v ramps 0 -> 0.22 while w ramps 0 -> 1 over one period: compare with a fine Euler sum.
    SimRobot robot(p);
    drive(robot, 1.0, 2.0, 1);
    double x = 0.0;
    double y = 0.0;
    const int n = 200000;
    const double h = 0.2 / n;
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) * h;
      const double yaw = 0.5 * 5.0 * t * t;
      x += 1.1 * t * std::cos(yaw) * h;
      y += 1.1 * t * std::sin(yaw) * h;
    }
    CHECK(robot.true_pose().x == Approx(x).margin(1e-7));
    CHECK(robot.true_pose().y == Approx(y).margin(1e-7));
    CHECK(robot.true_pose().yaw == Approx(0.1).epsilon(1e-12));
  }

  SECTION("off: the command acts at once") {
    p.robot.acceleration_limits = false;
    SimRobot robot(p);
    drive(robot, 1.0, 0.0, 1);
    CHECK(robot.true_pose().x == Approx(0.2));
  }
}

TEST_CASE("reset_to places the robot at rest") {
  SimParams p;
  p.robot.acceleration_limits = true;
  SimRobot robot(p);
  drive(robot, 0.5, 1.0, 5);
  robot.reset_to({1.0, 2.0, 3.0});
  CHECK(robot.true_pose().x == 1.0);
  CHECK(robot.pose()->y == 2.0);
  CHECK(robot.time_s() == 0.0);
  CHECK(robot.true_velocity().linear == 0.0);
  CHECK(robot.held_command() == qrecover::stop_command);
  robot.wait_for_tick();  // no command held: stays put
  CHECK(robot.true_pose().x == 1.0);
  CHECK_THROWS_AS(robot.reset_to({0.0, INFINITY, 0.0}), qrecover::InvalidInput);
}
