// The library's nominal prediction against the simulator: on an undamaged robot the predicted pose
// is where the robot really is when the next command starts to act.
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include <qrecover/random.hpp>
#include <qrecover/robot/command_latency.hpp>
#include <qrecover/training/trainer.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

using qrecover::CommandHistory;
using qrecover::LatencySplit;
using qrecover::Pose2D;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

TEST_CASE("the predicted pose is the undamaged robot's pose one latency later") {
  // The controller's period is 0.2 s; a twin simulator steps at 0.05 s with the same latency, so
  // the moment one latency after a controller tick is one of its ticks, even for 0.25 s.
  constexpr double period = 0.2;
  constexpr std::size_t substeps = 4;
  for (const double latency : {0.0, 0.1, 0.2, 0.25, 0.4, 0.55}) {
    CAPTURE(latency);
    SimParams p;
    p.period_s = period / substeps;
    p.damage.latency_s = latency;
    SimRobot robot(p);
    const LatencySplit split = LatencySplit::of(latency, period);
    const auto latency_substeps = static_cast<std::size_t>(std::lround(latency / p.period_s));
    CommandHistory<8> sent;
    qrecover::Rng rng(7);
    for (int tick = 0; tick < 40; ++tick) {
      const Pose2D predicted = qrecover::predict_pose(robot.true_pose(), sent, split, period);
      // Drive on with one more command and look where the robot is `latency` from now.
      SimRobot twin = robot;
      twin.command({0.0, 0.0});  // anything sent now acts only after the latency
      for (std::size_t i = 0; i < latency_substeps; ++i) {
        twin.wait_for_tick();
      }
      REQUIRE(twin.true_pose().x == Approx(predicted.x).margin(1e-12));
      REQUIRE(twin.true_pose().y == Approx(predicted.y).margin(1e-12));
      REQUIRE(twin.true_pose().yaw == Approx(predicted.yaw).margin(1e-12));

      const qrecover::VelocityCommand c{0.2, (qrecover::uniform01(rng) - 0.5) * 2.0};
      robot.command(c);
      sent.push(c);
      for (std::size_t i = 0; i < substeps; ++i) {
        robot.wait_for_tick();
      }
    }
  }
}

TEST_CASE("told the acceleration limits, the prediction follows the ramp of the limited robot") {
  constexpr double period = 0.2;
  constexpr std::size_t substeps = 4;
  for (const double latency : {0.1, 0.2, 0.25, 0.4}) {
    CAPTURE(latency);
    SimParams p;
    p.period_s = period / substeps;
    p.damage.latency_s = latency;
    p.robot.acceleration_limits = true;
    SimRobot robot(p);
    const LatencySplit split = LatencySplit::of(latency, period);
    const auto latency_substeps = static_cast<std::size_t>(std::lround(latency / p.period_s));
    qrecover::NominalBase base(split, period, p.robot.acceleration());
    CommandHistory<8> sent;
    qrecover::Rng rng(7);
    double worst_ramped = 0.0;
    double worst_unramped = 0.0;
    for (int tick = 0; tick < 40; ++tick) {
      const Pose2D predicted = base.predict(robot.true_pose(), sent);
      const Pose2D unramped = qrecover::predict_pose(robot.true_pose(), sent, split, period);
      SimRobot twin = robot;
      twin.command({0.0, 0.0});
      for (std::size_t i = 0; i < latency_substeps; ++i) {
        twin.wait_for_tick();
      }
      const Pose2D truth = twin.true_pose();
      worst_ramped =
          std::max(worst_ramped, std::hypot(truth.x - predicted.x, truth.y - predicted.y));
      worst_unramped =
          std::max(worst_unramped, std::hypot(truth.x - unramped.x, truth.y - unramped.y));
      REQUIRE(truth.yaw == Approx(predicted.yaw).margin(1e-9));

      // Turn-rate jumps of up to 1 rad/s take the Magni's 5 rad/s^2 a fifth of a second.
      const qrecover::VelocityCommand c{0.2, (qrecover::uniform01(rng) - 0.5) * 2.0};
      robot.command(c);
      sent.push(c);
      for (std::size_t i = 0; i < substeps; ++i) {
        robot.wait_for_tick();
      }
      base.advance(sent);
    }
    // Both cut the ramps into exact-mean pieces, at other instants (the twin's 0.05 s ticks): a
    // tenth of a micrometre apart.
    CHECK(worst_ramped < 1e-6);
    CHECK(worst_unramped > 1e-3);  // the ramp moves the robot by millimetres: it must be modelled
  }
}

TEST_CASE("without acceleration limits the nominal base is the plain prediction") {
  const LatencySplit split = LatencySplit::of(0.25, 0.2);
  qrecover::NominalBase base(split, 0.2, qrecover::AccelerationLimits{});
  CommandHistory<4> sent;
  sent.push({0.2, 0.3});
  sent.push({0.1, -0.4});
  base.advance(sent);
  CHECK(base.velocity() == qrecover::stop_command);  // nothing to follow
  const Pose2D start{1.0, 2.0, 0.3};
  const Pose2D a = base.predict(start, sent);
  const Pose2D b = qrecover::predict_pose(start, sent, split, 0.2);
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.yaw == b.yaw);
}

TEST_CASE("a predicting trainer bins the angle the next command will act on") {
  SimParams p;
  p.damage.latency_s = 0.2;
  p.start = {0.0, 0.05, 0.1};  // off the line: the angles change step to step
  SimRobot robot(p);
  qrecover::TrainerParams tp;
  tp.latency_s = 0.2;
  qrecover::Trainer<> trainer(tp);
  // The event's observations are references: keep copies.
  struct Seen {
    double next_angle;
    qrecover::PathError next_error;
  };
  std::vector<Seen> events;
  const auto keep = [&](const qrecover::StepEvent& e) {
    events.push_back({e.next.combined_angle, e.next.error});
  };
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, robot.path(), qrecover::EpisodeMode::train, record, keep);
  REQUIRE(events.size() > 10);
  const qrecover::CombinedAngle measured_angle = tp.angle;
  for (std::size_t n = 0; n + 1 < events.size(); ++n) {
    // Predicted at tick n + 1 through the command of step n = measured at tick n + 2.
    REQUIRE(events[n].next_angle == Approx(measured_angle(events[n + 1].next_error)).margin(1e-12));
  }
  SECTION("without prediction the state is the measured angle") {
    qrecover::Trainer<> plain(qrecover::TrainerParams{});
    events.clear();
    plain.run_episode(robot, robot.path(), qrecover::EpisodeMode::train, record, keep);
    REQUIRE(!events.empty());
    for (const Seen& e : events) {
      REQUIRE(e.next_angle == measured_angle(e.next_error));
    }
  }
}

TEST_CASE("a trainer told the acceleration limits predicts the limited robot's angle") {
  SimParams p;
  p.damage.latency_s = 0.2;
  p.robot.acceleration_limits = true;
  p.start = {0.0, 0.05, 0.1};
  qrecover::TrainerParams tp;
  tp.latency_s = 0.2;
  tp.guard.enabled = false;  // random turns of up to 50 deg/s, never the guard's
  using Learner = qrecover::Components<qrecover::SeedActionSet, qrecover::UniformRandomExplorer,
                                       qrecover::ConstantRate>;
  const qrecover::CombinedAngle measured_angle = tp.angle;
  double worst = 0.0;
  for (const bool told : {true, false}) {
    tp.acceleration = told ? p.robot.acceleration() : qrecover::AccelerationLimits{};
    SimRobot robot(p);
    qrecover::Trainer<Learner> trainer(tp, qrecover::seed_actions());
    std::vector<double> predicted, measured;
    qrecover::EpisodeRecord record;
    trainer.run_episode(robot, robot.path(), qrecover::EpisodeMode::train, record,
                        [&](const qrecover::StepEvent& e) {
                          predicted.push_back(e.next.combined_angle);
                          measured.push_back(measured_angle(e.next.error));
                        });
    REQUIRE(predicted.size() > 10);
    worst = 0.0;
    for (std::size_t n = 0; n + 1 < predicted.size(); ++n) {
      worst = std::max(worst, std::fabs(predicted[n] - measured[n + 1]));
    }
    CAPTURE(told, worst);
    CHECK((told ? worst < 1e-6 : worst > 1e-3));
  }
}

TEST_CASE("a prediction longer than the trainer keeps commands for is refused") {
  qrecover::TrainerParams tp;
  tp.latency_s = 1.6;  // 8 periods of 0.2 s
  CHECK_THROWS_WITH(qrecover::Trainer<>(tp), Catch::Contains("TrainerParams.latency_s = 1.6") &&
                                                 Catch::Contains("at most 7 control periods"));
  tp.latency_s = -0.1;
  CHECK_THROWS_WITH(qrecover::Trainer<>(tp), Catch::Contains("latency_s = -0.1"));
}

TEST_CASE("a delayed reward credits each decision with the measurement that shows its command") {
  SimParams p;
  p.damage.latency_s = 0.2;
  p.start = {0.0, 0.05, 0.1};
  SimRobot robot(p);
  qrecover::TrainerParams tp;
  tp.latency_s = 0.2;
  tp.guard.enabled = false;  // every decision is eligible to learn
  using Learner = qrecover::Components<qrecover::SeedActionSet, qrecover::UniformRandomExplorer,
                                       qrecover::ConstantRate, qrecover::CombinedAngleReward>;
  qrecover::Trainer<Learner> trainer(tp, qrecover::seed_actions());
  struct Seen {
    std::size_t state, action;
    double reward, measured_angle;
    bool learned;
  };
  std::vector<Seen> seen;
  qrecover::EpisodeRecord record;
  trainer.run_episode(
      robot, robot.path(), qrecover::EpisodeMode::train, record, [&](const qrecover::StepEvent& e) {
        seen.push_back({e.state.state, e.action, e.reward, tp.angle(e.next.error), e.learned});
      });
  REQUIRE(seen.size() > 10);
  // Step 0's measurement shows only the stop in flight: nothing to credit yet.
  CHECK_FALSE(seen[0].learned);
  CHECK(seen[0].reward == 0.0);
  const double scale = qrecover::CombinedAngleReward{}.scale_rad;
  for (std::size_t n = 1; n < seen.size(); ++n) {
    REQUIRE(seen[n].learned);
    REQUIRE(seen[n].reward == Approx(-std::fabs(seen[n].measured_angle) / scale));
  }
  CHECK(record.summary.learned_steps == seen.size() - 1);
  std::uint64_t updates = 0;
  for (std::size_t st = 0; st < trainer.table().states(); ++st) {
    for (std::size_t a = 0; a < trainer.table().actions(); ++a) {
      updates += trainer.table().visits(st, a);
    }
  }
  CHECK(updates == seen.size() - 1);  // the last decision's measurement never comes

  SECTION("switched off, each step is rewarded with its own next state") {
    tp.delay_reward = false;
    qrecover::Trainer<Learner> undelayed(tp, qrecover::seed_actions());
    seen.clear();
    undelayed.run_episode(
        robot, robot.path(), qrecover::EpisodeMode::train, record,
        [&](const qrecover::StepEvent& e) {
          seen.push_back({e.state.state, e.action, e.reward, e.next.combined_angle, e.learned});
        });
    REQUIRE(!seen.empty());
    for (const Seen& s : seen) {
      REQUIRE(s.learned);
      REQUIRE(s.reward == Approx(-std::fabs(s.measured_angle) / scale));
    }
  }
}
