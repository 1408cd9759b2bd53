// SimRobot as a RobotIO: latency, noise, random starts, damage changes and validation.
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/sim_drive.hpp"

#include <cmath>
#include <vector>

using qrecover::deg_to_rad;
using qrecover::EpisodeMode;
using qrecover::EpisodeStart;
using qrecover::Pose2D;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;
using qrecover_test::drive;

namespace {

struct Moments {
  double mean = 0.0;
  double stddev = 0.0;
};

Moments moments(const std::vector<double>& xs) {
  double sum = 0.0;
  for (double x : xs) {
    sum += x;
  }
  const double mean = sum / static_cast<double>(xs.size());
  double sq = 0.0;
  for (double x : xs) {
    sq += (x - mean) * (x - mean);
  }
  return {mean, std::sqrt(sq / static_cast<double>(xs.size() - 1))};
}

}  // namespace

static_assert(qrecover::is_robot_io_v<SimRobot>);

TEST_CASE("latency delays every command by exactly k periods") {
  for (std::size_t k : {1U, 2U, 5U}) {
    SimParams p;
    p.damage.latency_s = static_cast<double>(k) * p.period_s;
    SimRobot robot(p);
    robot.command({0.0, 1.0});
    for (std::size_t tick = 1; tick <= k; ++tick) {
      robot.wait_for_tick();
      REQUIRE(robot.true_pose().yaw == 0.0);  // still executing the initial stop
    }
    robot.wait_for_tick();
    CHECK(robot.true_pose().yaw == Approx(0.2));
    // A stop also arrives k periods late: the robot keeps turning meanwhile.
    robot.command(qrecover::stop_command);
    for (std::size_t tick = 1; tick <= k; ++tick) {
      robot.wait_for_tick();
    }
    CHECK(robot.true_pose().yaw == Approx(0.2 * static_cast<double>(k + 1)));
    robot.wait_for_tick();
    CHECK(robot.true_pose().yaw == Approx(0.2 * static_cast<double>(k + 1)));
  }
}

TEST_CASE("a latency between periods splits each period between two commands") {
  SimParams p;
  p.damage.latency_s = 0.25;  // 1 period and 0.05 s
  SimRobot robot(p);
  robot.command({0.0, 1.0});
  robot.wait_for_tick();
  CHECK(robot.true_pose().yaw == 0.0);
  robot.command({0.0, -1.0});
  robot.wait_for_tick();  // the first command acts for the last 0.15 s
  CHECK(robot.true_pose().yaw == Approx(0.15));
  robot.wait_for_tick();  // the first for 0.05 s, the second for 0.15 s
  CHECK(robot.true_pose().yaw == Approx(0.15 + 0.05 - 0.15));
  robot.wait_for_tick();  // the second for a whole period
  CHECK(robot.true_pose().yaw == Approx(0.05 - 0.2));

  SECTION("the whole move is the commands' integral, shifted by the latency") {
    SimParams q;
    q.damage.latency_s = 0.13;
    SimRobot late(q);
    late.command({0.2, 0.5});
    for (int i = 0; i < 10; ++i) {
      late.wait_for_tick();
    }
    late.command(qrecover::stop_command);
    late.wait_for_tick();
    // 2 s of commands minus the 0.13 s not yet acted at the end of the tenth period, plus
    // the 0.13 s that act at the start of the eleventh.
    CHECK(late.true_pose().yaw == Approx(0.5 * 2.0));
  }
}

TEST_CASE("a new episode empties the latency queue") {
  SimParams p;
  p.damage.latency_s = 0.6;
  SimRobot robot(p);
  drive(robot, 0.2, 1.0, 2);  // two turning commands queued
  robot.begin_episode(EpisodeStart{0, EpisodeMode::train});
  drive(robot, 0.0, 0.0, 4);
  CHECK(robot.true_pose().x == 0.0);
  CHECK(robot.true_pose().yaw == 0.0);
}

TEST_CASE("turn noise is seeded Gaussian with the configured std-dev") {
  SimParams p;
  p.damage.turn_noise_rad_s = deg_to_rad(2.0);
  p.seed = 7;
  SimRobot a(p);
  SimRobot b(p);
  std::vector<double> executed;
  a.command({0.2, 0.0});
  b.command({0.2, 0.0});
  for (int i = 0; i < 20000; ++i) {
    a.wait_for_tick();
    b.wait_for_tick();
    executed.push_back(a.true_velocity().angular);
    REQUIRE(a.true_pose().yaw == b.true_pose().yaw);  // same seed, same run
  }
  const Moments m = moments(executed);
  CHECK(std::fabs(m.mean) < 4.0 * deg_to_rad(2.0) / std::sqrt(20000.0));
  CHECK(m.stddev == Approx(deg_to_rad(2.0)).epsilon(0.03));
  // Odometry measures the real wheel motion, noise included.
  CHECK(a.pose()->yaw == a.true_pose().yaw);

  p.seed = 8;
  SimRobot c(p);
  drive(c, 0.2, 0.0, 10);
  SimRobot d(SimParams{a.params()});
  drive(d, 0.2, 0.0, 10);
  CHECK(c.true_pose().yaw != d.true_pose().yaw);
}

TEST_CASE("pose noise perturbs the reported x and y only, with the configured std-dev") {
  SimParams p;
  p.damage.pose_noise_m = 0.01;
  p.seed = 3;
  SimRobot robot(p);
  SimRobot twin(p);
  robot.command({0.2, 0.3});
  twin.command({0.2, 0.3});
  std::vector<double> dx;
  std::vector<double> dy;
  double cross = 0.0;
  for (int i = 0; i < 20000; ++i) {
    robot.wait_for_tick();
    twin.wait_for_tick();
    const Pose2D reported = *robot.pose();
    REQUIRE(reported.x == twin.pose()->x);
    REQUIRE(reported.yaw == robot.true_pose().yaw);
    dx.push_back(reported.x - robot.true_pose().x);
    dy.push_back(reported.y - robot.true_pose().y);
    cross += dx.back() * dy.back();
  }
  CHECK(moments(dx).stddev == Approx(0.01).epsilon(0.03));
  CHECK(moments(dy).stddev == Approx(0.01).epsilon(0.03));
  CHECK(std::fabs(moments(dx).mean) < 4.0 * 0.01 / std::sqrt(20000.0));
  CHECK(std::fabs(cross / 20000.0) < 0.05 * 0.01 * 0.01);  // x and y independent
  // The noise is on the reading: the odometry itself does not accumulate it.
  CHECK(robot.odometry_pose().x == robot.true_pose().x);
}

TEST_CASE("the Gaussian sampler is deterministic for a seed") {
  qrecover::Rng g1(11);
  qrecover::Rng g2(11);
  qrecover::sim::GaussianSampler s1;
  qrecover::sim::GaussianSampler s2;
  for (int i = 0; i < 1000; ++i) {
    REQUIRE(s1(g1) == s2(g2));
  }
}

TEST_CASE("random starts lie within the bounds, are seeded, and keep the path") {
  SimParams p;
  p.start = {1.0, 2.0, deg_to_rad(90.0)};  // path along +y through (1, 2)
  p.random_start = true;
  p.start_bounds.lateral_m = 0.1;
  p.start_bounds.yaw_rad = deg_to_rad(10.0);
  p.seed = 5;
  SimRobot robot(p);
  SimRobot twin(p);
  const qrecover::StraightLine path = robot.path();
  CHECK(path.origin().x == 1.0);
  CHECK(path.heading() == Approx(deg_to_rad(90.0)));
  double min_lateral = 1.0;
  double max_lateral = -1.0;
  double min_yaw = 1.0;
  double max_yaw = -1.0;
  for (std::size_t i = 0; i < 500; ++i) {
    const EpisodeMode mode = i % 3 == 0 ? EpisodeMode::evaluate : EpisodeMode::train;
    robot.begin_episode(EpisodeStart{i, mode});
    twin.begin_episode(EpisodeStart{i, mode});
    const Pose2D s = robot.true_pose();
    REQUIRE(s.x == twin.true_pose().x);
    REQUIRE(s.yaw == twin.true_pose().yaw);
    REQUIRE(robot.pose()->x == s.x);  // odometry starts at the truth
    const qrecover::PathError e = path.project(s);
    REQUIRE(std::fabs(e.progress) < 1e-12);
    REQUIRE(std::fabs(e.cross_track) <= 0.1);
    REQUIRE(std::fabs(e.heading_error) <= deg_to_rad(10.0) + 1e-12);
    min_lateral = std::min(min_lateral, e.cross_track);
    max_lateral = std::max(max_lateral, e.cross_track);
    min_yaw = std::min(min_yaw, e.heading_error);
    max_yaw = std::max(max_yaw, e.heading_error);
  }
  // Spread over the whole box, not a point.
  CHECK(min_lateral < -0.09);
  CHECK(max_lateral > 0.09);
  CHECK(min_yaw < deg_to_rad(-9.0));
  CHECK(max_yaw > deg_to_rad(9.0));

  p.seed = 6;
  SimRobot other(p);
  other.begin_episode(EpisodeStart{0, EpisodeMode::train});
  robot.begin_episode(EpisodeStart{0, EpisodeMode::train});
  SimRobot again(SimParams{robot.params()});
  again.begin_episode(EpisodeStart{0, EpisodeMode::train});
  CHECK(other.true_pose().x != again.true_pose().x);

  SECTION("without random_start every episode starts at the start pose") {
    p.random_start = false;
    SimRobot fixed(p);
    drive(fixed, 0.3, 0.2, 5);
    fixed.begin_episode(EpisodeStart{0, EpisodeMode::train});
    CHECK(fixed.true_pose().x == 1.0);
    CHECK(fixed.true_pose().y == 2.0);
    CHECK(fixed.time_s() == 0.0);
  }
}

TEST_CASE("a damage change applies from the given training episode; evaluations do not count") {
  SimParams p;
  p.damage.bias_rad_s = -0.1;
  qrecover::sim::DamageChange change;
  change.at_training_episode = 2;
  change.after.bias_rad_s = 0.3;
  change.after.latency_s = 0.8;
  p.change = change;
  SimRobot robot(p);
  std::size_t index = 0;
  const auto begin = [&](EpisodeMode mode) {
    robot.begin_episode(EpisodeStart{index++, mode});
    return robot.active_damage().bias_rad_s;
  };
  CHECK(begin(EpisodeMode::evaluate) == -0.1);
  CHECK(begin(EpisodeMode::train) == -0.1);  // training episode 0
  CHECK(begin(EpisodeMode::evaluate) == -0.1);
  CHECK(begin(EpisodeMode::evaluate) == -0.1);
  CHECK(begin(EpisodeMode::train) == -0.1);  // 1
  CHECK(begin(EpisodeMode::evaluate) == -0.1);
  CHECK_FALSE(robot.damage_change_applied());
  CHECK(begin(EpisodeMode::train) == 0.3);  // 2: changed
  CHECK(robot.active_damage().latency_s == 0.8);
  CHECK(begin(EpisodeMode::evaluate) == 0.3);
  CHECK(begin(EpisodeMode::train) == 0.3);
  CHECK(robot.training_episodes_begun() == 4);
  CHECK(robot.damage_change_applied());

  // The new latency acts in the episode.
  drive(robot, 0.0, 1.0, 4);
  CHECK(robot.true_pose().yaw == 0.0);
  drive(robot, 0.0, 1.0, 1);
  CHECK(robot.true_pose().yaw == Approx(0.2 * 1.3));

  SECTION("at episode 0 the change acts from the first training episode") {
    p.change->at_training_episode = 0;
    SimRobot early(p);
    early.begin_episode(EpisodeStart{0, EpisodeMode::evaluate});
    CHECK(early.active_damage().bias_rad_s == -0.1);
    early.begin_episode(EpisodeStart{1, EpisodeMode::train});
    CHECK(early.active_damage().bias_rad_s == 0.3);
  }
}

TEST_CASE("invalid parameters throw InvalidParameter naming the field and value") {
  using Catch::Contains;
  using qrecover::InvalidParameter;
  SimParams p;

  SECTION("period") {
    p.period_s = -0.2;
    CHECK_THROWS_MATCHES(
        SimRobot(p), InvalidParameter,
        Catch::Matchers::Message(
            "invalid parameter SimParams.period_s = -0.2: must be finite and > 0"));
    p.period_s = 0.0;
    CHECK_THROWS_AS(SimRobot(p), InvalidParameter);
  }
  SECTION("motor ratio") {
    p.damage.motor_ratio = 0.0;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.motor_ratio = 0"));
    p.damage.motor_ratio = -1.0;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.motor_ratio = -1"));
  }
  SECTION("NaN and infinity") {
    p.damage.bias_rad_s = std::nan("");
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.bias_rad_s = nan"));
    p.damage.bias_rad_s = 0.0;
    p.start.yaw = INFINITY;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.start.yaw = inf"));
    p.start.yaw = 0.0;
    p.robot.max_angular_rad_s = std::nan("");
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.robot.max_angular_rad_s = nan"));
  }
  SECTION("other fields") {
    p.damage.wheel_radius_scale = 0.0;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.wheel_radius_scale"));
    p.damage.wheel_radius_scale = 1.0;
    p.damage.turn_noise_rad_s = -0.1;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.turn_noise_rad_s = -0.1"));
    p.damage.turn_noise_rad_s = 0.0;
    p.damage.pose_noise_m = -1.0;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.pose_noise_m"));
    p.damage.pose_noise_m = 0.0;
    p.damage.latency_s = -0.1;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.latency_s = -0.1"));
    p.damage.latency_s = 10.5;  // more than a learner can be told
    CHECK_THROWS_WITH(SimRobot(p),
                      Contains("SimParams.damage.latency_s = 10.5") && Contains("in [0, 10]"));
    p.damage.latency_s = 8.0;  // 40 periods of 0.2 s: fits
    CHECK_NOTHROW(SimRobot(p));
    p.period_s = 0.001;  // 8000 periods: more than the ring holds
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.damage.latency_s = 8") &&
                                       Contains("at most 1000 control periods"));
    p.period_s = 0.2;
    p.damage.latency_s = 0.0;
    p.robot.wheel_separation_m = 0.0;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.robot.wheel_separation_m = 0"));
    p.robot.wheel_separation_m = 0.33;
    p.start_bounds.lateral_m = -0.1;
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.start_bounds.lateral_m"));
    p.start_bounds.lateral_m = 0.1;
    p.change = qrecover::sim::DamageChange{3, {}};
    p.change->after.motor_ratio = std::nan("");
    CHECK_THROWS_WITH(SimRobot(p), Contains("SimParams.change.after.motor_ratio = nan"));
  }
  SECTION("standalone validate() and set_damage") {
    qrecover::sim::DamageParams d;
    d.odom_yaw_drift_rad_per_m = INFINITY;
    CHECK_THROWS_WITH(d.validate(), Contains("DamageParams.odom_yaw_drift_rad_per_m = inf"));
    qrecover::sim::DiffDriveParams r;
    r.max_linear_accel_m_s2 = -1.1;
    CHECK_THROWS_WITH(r.validate(), Contains("DiffDriveParams.max_linear_accel_m_s2 = -1.1"));
    SimRobot robot(p);
    CHECK_THROWS_AS(robot.set_damage(d), InvalidParameter);
    CHECK(robot.active_damage().odom_yaw_drift_rad_per_m == 0.0);  // unchanged
  }
  SECTION("defaults are valid") { CHECK_NOTHROW(p.validate()); }
}
