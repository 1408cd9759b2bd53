// The trainer when things go wrong: lost poses, aborts, a refusing robot, exceptions, bad
// parameters; the robot is left stopped on every exit.
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/combined_angle.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/learning/q_learner.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/toy_robot.hpp"
#include "trainer_fixtures.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

// The fixtures and the names the tests use (trainer_fixtures.hpp).
using namespace trainer_test;

TEST_CASE("a lost pose stops the robot, is not learned from, and the episode resumes") {
  for (const bool as_nan : {false, true}) {
    INFO((as_nan ? "NaN pose" : "no pose"));
    auto trainer = qrecover::presets::optimized_trainer(4);
    ToyRobot robot;
    robot.sensor = losing_pose(5, 8, as_nan);  // ticks 5, 6, 7
    const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
    const auto& s = record.summary;

    REQUIRE(s.end == EpisodeEnd::terminated);
    CHECK(s.stale_ticks == 3);
    // the step whose outcome was lost (step 4, ending at tick 5) is missing
    REQUIRE(s.steps == record.steps.size());
    for (const StepRecord& step : record.steps) {
      REQUIRE(step.step != 4);
    }
    REQUIRE(record.steps.size() > 5);
    CHECK(record.steps[3].step == 3);
    CHECK(record.steps[4].step == 5);
    CHECK(robot.total_ticks == s.steps + 1 + s.stale_ticks);
    // stop commands on every stale tick, then driving again
    std::vector<bool> stop_at_tick(robot.total_ticks + 1, false);
    for (const auto& c : robot.commands) {
      if (c.tick >= 5 && c.tick <= 7) {
        REQUIRE(is_stop(c.command));
        stop_at_tick[c.tick] = true;
      }
    }
    CHECK((stop_at_tick[5] && stop_at_tick[6] && stop_at_tick[7]));
    // nothing learned from the gap: one visit per learned record, no more
    std::size_t learned = 0;
    for (const StepRecord& step : record.steps) {
      learned += step.learned ? 1U : 0U;
    }
    CHECK(learned == s.learned_steps);
    CHECK(trainer.table().total_visits() == learned);
    require_stopped(robot);
  }
}

TEST_CASE("the episode aborts when the pose stays lost for more than max_stale_ticks") {
  for (const bool as_nan : {false, true}) {
    INFO((as_nan ? "NaN pose" : "no pose"));
    TrainerParams p = optimized_params(4);
    p.max_stale_ticks = 5;
    {
      auto trainer = optimized(p);
      ToyRobot robot;
      robot.sensor = losing_pose(5, 10, as_nan);  // 5 lost ticks: tolerated
      const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
      CHECK(record.summary.end == EpisodeEnd::terminated);
      CHECK(record.summary.stale_ticks == 5);
    }
    {
      auto trainer = optimized(p);
      ToyRobot robot;
      robot.sensor = losing_pose(5, 11, as_nan);  // 6 lost ticks: one too many
      const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
      CHECK(record.summary.end == EpisodeEnd::aborted);
      CHECK(record.summary.abort_reason == AbortReason::stale_pose);
      CHECK(record.summary.stale_ticks == 6);
      CHECK(record.summary.steps == 4);
      CHECK(robot.total_ticks == 10);  // 4 steps, the lost one, 5 waits
      CHECK(trainer.table().total_visits() == record.summary.learned_steps);
      require_stopped(robot);
      // every command after the pose was lost is a stop
      for (const auto& c : robot.commands) {
        if (c.tick >= 5) {
          REQUIRE(is_stop(c.command));
        }
      }
    }
    {
      auto trainer = optimized(p);
      ToyRobot robot;
      robot.sensor = losing_pose(0, 1000, as_nan);  // never a pose
      const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
      CHECK(record.summary.end == EpisodeEnd::aborted);
      CHECK(record.summary.abort_reason == AbortReason::stale_pose);
      CHECK(record.summary.steps == 0);
      CHECK(record.summary.stale_ticks == 6);
      CHECK(trainer.table().total_visits() == 0);
      for (const auto& c : robot.commands) {
        REQUIRE(is_stop(c.command));
      }
    }
  }
}

TEST_CASE("wait_for_tick returning false aborts the episode") {
  auto trainer = qrecover::presets::optimized_trainer(8);
  // The episode of `robot` ends aborted by the shutdown after `steps` steps, the robot stopped.
  const auto shut_down_after = [&](ToyRobot& robot, std::size_t steps) {
    const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
    CHECK(record.summary.end == EpisodeEnd::aborted);
    CHECK(record.summary.abort_reason == AbortReason::shutdown);
    CHECK(record.summary.steps == steps);
    require_stopped(robot);
    return record;
  };
  SECTION("while driving") {
    ToyRobot robot;
    robot.shutdown_at_tick = 7;
    CHECK(shut_down_after(robot, 7).steps.size() == 7);
  }
  SECTION("while waiting for a pose") {
    ToyRobot robot;
    robot.sensor = losing_pose(3, 1000, false);
    robot.shutdown_at_tick = 4;
    shut_down_after(robot, 2);
  }
  SECTION("before the first step") {
    ToyRobot robot;
    robot.shutdown_at_tick = 0;
    shut_down_after(robot, 0);
    CHECK(trainer.table().total_visits() == 0);
  }
}

TEST_CASE("a robot that refuses an episode: aborted, nothing counted, robot stopped") {
  auto trainer = qrecover::presets::optimized_trainer(8);
  ToyRobot robot;
  robot.refuse_from_episode = 1;
  REQUIRE(trainer.run_episode(robot, line, EpisodeMode::train).summary.end ==
          EpisodeEnd::terminated);
  const std::size_t ticks = robot.total_ticks;
  const EpisodeRecord refused = trainer.run_episode(robot, line, EpisodeMode::train);
  CHECK(refused.summary.end == EpisodeEnd::aborted);
  CHECK(refused.summary.abort_reason == AbortReason::refused);
  CHECK(refused.summary.steps == 0);
  CHECK(refused.summary.index == 1);
  CHECK(trainer.training_episodes() == 1);
  CHECK(trainer.episodes_started() == 1);
  CHECK(robot.total_ticks == ticks);
  require_stopped(robot);
}

TEST_CASE("the robot is told which episode starts, in which mode") {
  auto trainer = qrecover::presets::optimized_trainer(9);
  ToyRobot robot;
  trainer.run_episode(robot, line, EpisodeMode::train);
  trainer.run_episode(robot, line, EpisodeMode::evaluate);
  trainer.run_episode(robot, line, EpisodeMode::train);
  REQUIRE(robot.starts.size() == 3);
  CHECK(robot.starts[0].index == 0);
  CHECK(robot.starts[1].index == 1);
  CHECK(robot.starts[2].index == 2);
  CHECK(robot.starts[0].mode == EpisodeMode::train);
  CHECK(robot.starts[1].mode == EpisodeMode::evaluate);
  CHECK(robot.starts[2].mode == EpisodeMode::train);
  CHECK(trainer.training_episodes() == 2);
  CHECK(trainer.episodes_started() == 3);
}

TEST_CASE("the last command after every episode is the zero command") {
  struct Case {
    const char* name;
    std::size_t max_steps;
    std::optional<std::size_t> shutdown_at;
    bool lose_pose;
  };
  const std::vector<Case> cases{{"terminated", 300, std::nullopt, false},
                                {"truncated", 5, std::nullopt, false},
                                {"shutdown", 300, 3, false},
                                {"stale", 300, std::nullopt, true}};
  for (const Case& c : cases) {
    INFO(c.name);
    TrainerParams p = optimized_params(10);
    p.max_steps = c.max_steps;
    p.control_period_s = 4.0;  // lets the 5-step case be truncated rather than refused
    auto trainer = optimized(p);
    ToyRobot robot;
    robot.shutdown_at_tick = c.shutdown_at;
    if (c.lose_pose) {
      robot.sensor = losing_pose(2, 1000, false);
    }
    for (const EpisodeMode mode : {EpisodeMode::train, EpisodeMode::evaluate}) {
      robot.commands.clear();
      trainer.run_episode(robot, line, mode);
      require_stopped(robot);
    }
  }
}

TEST_CASE("an exception from a component still leaves the robot stopped") {
  int calls = 0;
  const auto failing_reward = [&calls](const qrecover::RewardInput&) -> double {
    if (++calls == 10) {
      throw std::runtime_error("reward failed");
    }
    return 0.0;
  };
  qrecover::Trainer<qrecover::Components<qrecover::SeedActionSet, qrecover::LeastVisitedExplorer,
                                         qrecover::VisitCountRate, decltype(failing_reward)>>
      trainer(optimized_params(1), qrecover::seed_actions(), {}, {}, failing_reward);
  ToyRobot robot;
  CHECK_THROWS_WITH(trainer.run_episode(robot, line, EpisodeMode::train), "reward failed");
  require_stopped(robot);
}

TEST_CASE("a non-finite reward is an error in every mode, naming the reward") {
  for (const EpisodeMode mode : {EpisodeMode::train, EpisodeMode::evaluate}) {
    INFO(qrecover::to_string(mode));
    const auto nan_reward = [](const qrecover::RewardInput& in) {
      return in.next.error.progress > 1.0 ? nan_value : -1.0;
    };
    qrecover::Trainer<qrecover::Components<qrecover::SeedActionSet, qrecover::LeastVisitedExplorer,
                                           qrecover::VisitCountRate, decltype(nan_reward)>>
        trainer(optimized_params(1), qrecover::seed_actions(), {}, {}, nan_reward);
    ToyRobot robot;
    const std::string msg = qrecover_test::message_of<qrecover::InvalidInput>(
        [&] { trainer.run_episode(robot, line, mode); });
    CHECK_THAT(msg, Contains("reward") && Contains("nan"));
    CHECK(trainer.table().values().allFinite());
    require_stopped(robot);
  }
}

TEST_CASE("bad trainer parameters are refused, naming the parameter and value") {
  const auto message = [](auto change) {
    TrainerParams p;
    change(p);
    return qrecover_test::message_of<qrecover::InvalidParameter>([&] { optimized(p); });
  };
  CHECK_THAT(message([](TrainerParams& p) { p.episode_length_m = 0.0; }),
             Contains("TrainerParams.episode_length_m = 0"));
  CHECK_THAT(message([](TrainerParams& p) { p.episode_length_m = nan_value; }),
             Contains("TrainerParams.episode_length_m = nan"));
  CHECK_THAT(message([](TrainerParams& p) { p.max_steps = 0; }),
             Contains("TrainerParams.max_steps = 0"));
  CHECK_THAT(message([](TrainerParams& p) { p.learning.gamma = 1.5; }),
             Contains("QLearningParams.gamma = 1.5"));
  CHECK_THAT(message([](TrainerParams& p) { p.angle.lookahead_m = -1.0; }),
             Contains("CombinedAngle.lookahead_m = -1"));
  CHECK_THAT(message([](TrainerParams& p) { p.pass.tolerance_m = 0.0; }),
             Contains("PassCriterion.tolerance_m = 0"));

  // components are validated too
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([] {
               qrecover::presets::OptimizedTrainer t(TrainerParams{}, qrecover::seed_actions(), {},
                                                     qrecover::VisitCountRate{0.0, 0.0});
             }),
             Contains("VisitCountRate.omega = 0"));
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([] {
               qrecover::EpsilonGreedyExplorer e;
               e.schedule.start = 1.5;
               struct Epsilon : qrecover::DefaultComponents {
                 using Explorer = qrecover::EpsilonGreedyExplorer;
               };
               qrecover::Trainer<Epsilon> t(TrainerParams{}, qrecover::seed_actions(), e);
             }),
             Contains("EpsilonSchedule.start = 1.5"));
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([] {
               struct Continuous : qrecover::DefaultComponents {
                 using Reward = qrecover::CombinedAngleReward;
               };
               qrecover::Trainer<Continuous> t(TrainerParams{}, qrecover::seed_actions(), {}, {},
                                               qrecover::CombinedAngleReward{0.0});
             }),
             Contains("CombinedAngleReward.scale_rad = 0"));
}

TEST_CASE("a step cap that cannot reach the goal is refused before anything moves") {
  TrainerParams p = optimized_params(1);
  p.control_period_s = 0.05;  // 300 steps of 0.05 s at 0.2 m/s: 3 m, short of 4 m
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] { optimized(p); }),
             Contains("TrainerParams.max_steps = 300: cannot reach episode_length_m = 4 m"));
  p.max_steps = 400;  // exactly 4 m
  CHECK_NOTHROW(optimized(p));
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>([&] {
               TrainerParams q = optimized_params(1);
               q.control_period_s = 0.0;
               optimized(q);
             }),
             Contains("TrainerParams.control_period_s = 0"));
}

TEST_CASE("a path shorter than the pass window is refused, naming both lengths") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  const auto refusal = [&](const auto& path) {
    ToyRobot robot;
    const std::string msg = qrecover_test::message_of<qrecover::InvalidParameter>(
        [&] { trainer.run_episode(robot, path, EpisodeMode::train); });
    CHECK(robot.starts.empty());  // refused before the robot was asked to start
    return msg;
  };
  for (const double length : {1e-12, 2.9}) {
    INFO(length);
    CHECK_THAT(refusal(qrecover::Polyline({{0.0, 0.0}, {length, 0.0}})),
               Contains("path length") && Contains("PassCriterion.window_m = 3 m"));
  }
  struct PointPath {  // a user's path type of no length at all
    qrecover::PathError project(const qrecover::Pose2D& /*pose*/) const { return {}; }
    double length() const { return 0.0; }
  };
  CHECK_THAT(refusal(PointPath{}), Contains("path length = 0"));
}
