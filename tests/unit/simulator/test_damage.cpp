// What each damage model does to the true motion and to the odometry the learner sees.
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/sim_drive.hpp"

#include <cmath>

using qrecover::deg_to_rad;
using qrecover::Pose2D;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;
using qrecover_test::drive;

TEST_CASE("a bias curves an open-loop robot by exactly bias * t, and odometry sees it") {
  const double bias = deg_to_rad(-10.0);
  SimParams p;
  p.damage.bias_rad_s = bias;
  SimRobot robot(p);
  for (int tick = 1; tick <= 50; ++tick) {
    drive(robot, 0.2, 0.0, 1);
    const double t = 0.2 * tick;
    REQUIRE(robot.time_s() == Approx(t));
    REQUIRE(robot.true_pose().yaw == Approx(bias * t).epsilon(1e-12));
  }
  // On the circle of radius v / |bias|, turning clockwise.
  const double radius = 0.2 / bias;  // signed
  const double t = 10.0;
  CHECK(robot.true_pose().x == Approx(radius * std::sin(bias * t)).epsilon(1e-12));
  CHECK(robot.true_pose().y == Approx(radius * (1.0 - std::cos(bias * t))).epsilon(1e-12));
  CHECK(robot.pose()->yaw == robot.true_pose().yaw);
  CHECK(robot.pose()->y == robot.true_pose().y);

  // A command of -bias cancels it exactly.
  SimRobot compensated(p);
  drive(compensated, 0.2, -bias, 50);
  CHECK(compensated.true_pose().yaw == Approx(0.0).margin(1e-15));
  CHECK(compensated.true_pose().y == Approx(0.0).margin(1e-15));
}

TEST_CASE("a robot commanded to stop stays still whatever the bias and noise") {
  SimParams p;
  p.damage.bias_rad_s = 0.3;
  p.damage.turn_noise_rad_s = 0.1;
  SimRobot robot(p);
  drive(robot, 0.0, 0.0, 10);
  CHECK(robot.true_pose().yaw == 0.0);
  CHECK(robot.true_pose().x == 0.0);
  p.damage.turn_noise_rad_s = 0.0;
  SimRobot spinning(p);
  drive(spinning, 0.0, 0.1, 1);  // turning on the spot: the bias acts
  CHECK(spinning.true_pose().yaw == Approx((0.1 + 0.3) * 0.2));
}

TEST_CASE("a weaker right motor curves the robot clockwise; odometry follows the truth") {
  SimParams p;
  p.damage.motor_ratio = 0.9;
  SimRobot robot(p);
  drive(robot, 0.2, 0.0, 25);  // 5 s
  // Right wheel at 0.18 m/s, left at 0.2: v = 0.19, w = -0.02 / 0.33.
  CHECK(robot.true_velocity().linear == Approx(0.19));
  CHECK(robot.true_velocity().angular == Approx(-0.02 / 0.33));
  CHECK(robot.true_pose().yaw == Approx(-0.02 / 0.33 * 5.0));
  CHECK(robot.true_pose().y < -0.05);
  // The encoders measure the slower wheel: odometry reports the same curve.
  CHECK(robot.pose()->x == Approx(robot.true_pose().x).margin(1e-12));
  CHECK(robot.pose()->y == Approx(robot.true_pose().y).margin(1e-12));
  CHECK(robot.pose()->yaw == Approx(robot.true_pose().yaw).margin(1e-12));

  SimParams stronger;
  stronger.damage.motor_ratio = 1.1;
  SimRobot robot2(stronger);
  drive(robot2, 0.2, 0.0, 25);
  CHECK(robot2.true_pose().yaw > 0.0);
  CHECK(robot2.true_pose().y > 0.05);
}

TEST_CASE("a flat right tyre curves the robot clockwise while the odometry says straight") {
  SimParams p;
  p.damage.wheel_radius_scale = 0.95;
  SimRobot robot(p);
  drive(robot, 0.2, 0.0, 25);  // 5 s
  // Right wheel covers 0.95 x 0.2 m/s.
  CHECK(robot.true_velocity().linear == Approx(0.195));
  CHECK(robot.true_velocity().angular == Approx(-0.01 / 0.33));
  CHECK(robot.true_pose().yaw == Approx(-0.01 / 0.33 * 5.0));
  CHECK(robot.true_pose().y < -0.03);
  // The encoders count the commanded wheel turns and assume the nominal radius.
  CHECK(robot.odometry_velocity().linear == Approx(0.2).epsilon(1e-14));
  CHECK(robot.odometry_velocity().angular == Approx(0.0).margin(1e-15));
  CHECK(robot.pose()->x == Approx(1.0).epsilon(1e-13));
  CHECK(robot.pose()->y == Approx(0.0).margin(1e-14));
  CHECK(robot.pose()->yaw == Approx(0.0).margin(1e-14));

  // A commanded turn is reported as commanded, while the truth turns differently.
  SimRobot turning(p);
  drive(turning, 0.2, 0.5, 5);
  CHECK(turning.pose()->yaw == Approx(0.5).epsilon(1e-13));
  CHECK(turning.true_pose().yaw < 0.5);

  SimParams bigger;
  bigger.damage.wheel_radius_scale = 1.05;
  SimRobot robot2(bigger);
  drive(robot2, 0.2, 0.0, 25);
  CHECK(robot2.true_pose().y > 0.03);
  CHECK(robot2.pose()->y == Approx(0.0).margin(1e-14));
}

TEST_CASE("odometry yaw drift: the reported yaw drifts per metre while the truth goes straight") {
  SimParams p;
  p.damage.odom_yaw_drift_rad_per_m = 0.1;
  SimRobot robot(p);
  drive(robot, 0.2, 0.0, 10);  // 0.4 m
  CHECK(robot.true_pose().yaw == 0.0);
  CHECK(robot.true_pose().y == 0.0);
  CHECK(robot.pose()->yaw == Approx(0.04).epsilon(1e-13));
  CHECK(robot.pose()->y > 0.0);  // odometry believes it curved left
  // Per metre driven, forwards or backwards.
  drive(robot, -0.2, 0.0, 10);
  CHECK(robot.pose()->yaw == Approx(0.08).epsilon(1e-13));
  // Turning on the spot drives no distance and adds no drift.
  drive(robot, 0.0, 0.5, 4);
  CHECK(robot.true_pose().yaw == Approx(0.4).epsilon(1e-13));
  CHECK(robot.pose()->yaw == Approx(0.48).epsilon(1e-13));
}

TEST_CASE("damages compose") {
  SimParams p;
  p.damage.bias_rad_s = 0.05;
  p.damage.motor_ratio = 0.9;
  p.damage.wheel_radius_scale = 0.95;
  p.damage.odom_yaw_drift_rad_per_m = 0.02;
  SimRobot robot(p);
  drive(robot, 0.2, 0.1, 1);
  // Right wheel: 0.855 x (0.2 + 0.1 x 0.165); left: 0.2 - 0.1 x 0.165.
  const double right = 0.855 * (0.2 + 0.0165);
  const double left = 0.2 - 0.0165;
  const double v = 0.5 * (right + left);
  const double w = (right - left) / 0.33 + 0.05;
  CHECK(robot.true_velocity().linear == Approx(v).epsilon(1e-13));
  CHECK(robot.true_velocity().angular == Approx(w).epsilon(1e-13));
  // Odometry: the right wheel's true distance divided by the radius scale, plus the drift.
  const double right_odo = (v + w * 0.165) / 0.95;
  const double left_odo = v - w * 0.165;
  const double v_odo = 0.5 * (right_odo + left_odo);
  CHECK(robot.odometry_velocity().linear == Approx(v_odo).epsilon(1e-13));
  CHECK(robot.odometry_velocity().angular ==
        Approx((right_odo - left_odo) / 0.33 + 0.02 * v_odo).epsilon(1e-13));
  CHECK(robot.pose()->yaw == Approx(robot.odometry_velocity().angular * 0.2).epsilon(1e-13));
}

TEST_CASE("set_damage changes the damage at once and keeps the pose") {
  SimRobot robot(SimParams{});
  drive(robot, 0.2, 0.0, 5);
  qrecover::sim::DamageParams d;
  d.bias_rad_s = 0.1;
  robot.set_damage(d);
  CHECK(robot.active_damage().bias_rad_s == 0.1);
  CHECK(robot.true_pose().x == Approx(0.2));
  drive(robot, 0.2, 0.0, 5);
  CHECK(robot.true_pose().yaw == Approx(0.1));
}
