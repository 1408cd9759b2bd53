#include <qrecover/geometry/path.hpp>
#include <qrecover/seed.hpp>
#include <qrecover/training/session.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/scripted_robot.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::EpisodeMode;
using qrecover::EpisodeRecord;
using qrecover::SessionParams;
using qrecover::SessionResult;
using qrecover_test::ScriptedRobot;

namespace {

const qrecover::StraightLine line({0.0, 0.0}, 0.0);

SessionParams session(std::size_t training, std::size_t eval_every, bool stop_when_passed = false) {
  SessionParams p;
  p.training_episodes = training;
  p.eval_every = eval_every;
  p.stop_when_passed = stop_when_passed;
  return p;
}

/// Runs a session on a scripted robot and keeps every episode the callback saw.
struct Run {
  SessionResult result;
  std::vector<EpisodeMode> seen;
  std::vector<bool> passed;
};

template <class Robot>
Run run(Robot& robot, const SessionParams& params) {
  auto trainer = qrecover::seed::optimized_trainer(1);
  Run r;
  r.result = qrecover::run_session(trainer, robot, line, params, [&](const EpisodeRecord& e) {
    r.seen.push_back(e.summary.mode);
    r.passed.push_back(e.summary.passed);
  });
  return r;
}

std::vector<EpisodeMode> pattern(std::size_t training, std::size_t eval_every) {
  std::vector<EpisodeMode> out;
  for (std::size_t i = 1; i <= training; ++i) {
    out.push_back(EpisodeMode::train);
    if (eval_every != 0 && i % eval_every == 0) {
      out.push_back(EpisodeMode::evaluate);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("the scripted robot passes or fails evaluations as told") {
  auto trainer = qrecover::seed::optimized_trainer(1);
  ScriptedRobot robot({true, false});
  const EpisodeRecord pass = trainer.run_episode(robot, line, EpisodeMode::evaluate);
  const EpisodeRecord fail = trainer.run_episode(robot, line, EpisodeMode::evaluate);
  const EpisodeRecord train = trainer.run_episode(robot, line, EpisodeMode::train);
  CHECK(pass.summary.passed);
  CHECK_FALSE(fail.summary.passed);
  CHECK(fail.summary.end == qrecover::EpisodeEnd::terminated);  // it reached 4 m, off the line
  CHECK(train.summary.end == qrecover::EpisodeEnd::terminated);
}

TEST_CASE("an evaluation every 2 training episodes; first pass and later failures counted") {
  ScriptedRobot robot({false, false, true, false, true, true});
  const Run r = run(robot, session(12, 2));
  CHECK(robot.modes == pattern(12, 2));
  CHECK(r.seen == robot.modes);  // the callback saw every episode
  CHECK(r.result.training_episodes == 12);
  CHECK(r.result.evaluations == 6);
  CHECK(r.result.passed_evaluations == 3);
  REQUIRE(r.result.episodes_to_learn.has_value());
  CHECK(*r.result.episodes_to_learn == 6);  // the third evaluation, after training episode 6
  CHECK(r.result.failed_after_learning == 1);
  CHECK(r.result.last_evaluation_passed);
  CHECK_FALSE(r.result.aborted);
  CHECK(robot.last_command == qrecover::stop_command);
}

TEST_CASE("an evaluation every 3 training episodes") {
  ScriptedRobot robot({true, false, false});
  const Run r = run(robot, session(10, 3));
  CHECK(robot.modes == pattern(10, 3));
  CHECK(r.result.training_episodes == 10);
  CHECK(r.result.evaluations == 3);
  CHECK(r.result.passed_evaluations == 1);
  REQUIRE(r.result.episodes_to_learn.has_value());
  CHECK(*r.result.episodes_to_learn == 3);
  CHECK(r.result.failed_after_learning == 2);
  CHECK_FALSE(r.result.last_evaluation_passed);
}

TEST_CASE("failures before the first pass are not forgetting; never passing leaves it unset") {
  ScriptedRobot never({false, false, false, false});
  const Run r = run(never, session(8, 2));
  CHECK(r.result.evaluations == 4);
  CHECK(r.result.passed_evaluations == 0);
  CHECK_FALSE(r.result.episodes_to_learn.has_value());
  CHECK(r.result.failed_after_learning == 0);
  CHECK_FALSE(r.result.last_evaluation_passed);
}

TEST_CASE("eval_every 0 never evaluates") {
  ScriptedRobot robot({true});
  const Run r = run(robot, session(5, 0));
  CHECK(robot.modes == pattern(5, 0));
  CHECK(r.result.training_episodes == 5);
  CHECK(r.result.evaluations == 0);
  CHECK_FALSE(r.result.episodes_to_learn.has_value());
}

TEST_CASE("stop_when_passed ends the session at the first passing evaluation") {
  ScriptedRobot robot({false, true, true});
  const Run r = run(robot, session(30, 2, true));
  CHECK(robot.modes == pattern(4, 2));
  CHECK(r.result.training_episodes == 4);
  CHECK(r.result.evaluations == 2);
  REQUIRE(r.result.episodes_to_learn.has_value());
  CHECK(*r.result.episodes_to_learn == 4);
  CHECK_FALSE(r.result.aborted);
}

TEST_CASE("episodes_to_learn counts the trainer's training episodes, also earlier ones") {
  auto trainer = qrecover::seed::optimized_trainer(1);
  trainer.set_training_episodes(10);  // resumed from a saved table
  ScriptedRobot robot({true});
  const SessionResult r =
      qrecover::run_session(trainer, robot, line, session(2, 2), [](const EpisodeRecord&) {});
  CHECK(r.training_episodes == 2);
  REQUIRE(r.episodes_to_learn.has_value());
  CHECK(*r.episodes_to_learn == 12);
}

TEST_CASE("a callback returning false stops the session") {
  auto trainer = qrecover::seed::optimized_trainer(1);
  ScriptedRobot robot({true, true});
  int calls = 0;
  const SessionResult r = qrecover::run_session(trainer, robot, line, session(10, 2),
                                                [&](const EpisodeRecord&) { return ++calls < 3; });
  CHECK(calls == 3);  // train, train, evaluate
  CHECK(r.aborted);
  CHECK(r.training_episodes == 2);
  CHECK(r.evaluations == 1);
  CHECK(robot.modes.size() == 3);
}

TEST_CASE("a robot that shuts down mid-episode ends the session, and that episode is not counted") {
  SECTION("during a training episode") {
    ScriptedRobot robot({true, true});
    robot.shutdown_in_episode = 3;  // T T E [T: shuts down]
    robot.shutdown_at_tick = 10;
    const Run r = run(robot, session(10, 2));
    CHECK(r.result.aborted);
    CHECK(robot.modes.size() == 4);  // no episode is begun after the shutdown
    CHECK(r.seen.size() == 4);       // the callback saw the aborted one too
    CHECK(r.result.training_episodes == 2);
    CHECK(r.result.evaluations == 1);
    CHECK(robot.last_command == qrecover::stop_command);
  }
  SECTION("during an evaluation after learning: not a failed evaluation") {
    ScriptedRobot robot({true, true});
    robot.shutdown_in_episode = 5;  // T T E T T [E: shuts down]
    robot.shutdown_at_tick = 10;
    const Run r = run(robot, session(10, 2));
    CHECK(r.result.aborted);
    CHECK(robot.modes.size() == 6);
    CHECK(r.result.training_episodes == 4);
    CHECK(r.result.evaluations == 1);
    CHECK(r.result.passed_evaluations == 1);
    CHECK(r.result.failed_after_learning == 0);
    CHECK(r.result.last_evaluation_passed);
  }
}

TEST_CASE("a robot that refuses an episode ends the session") {
  qrecover_test::ToyRobot robot;
  robot.refuse_from_episode = 3;
  const Run r = run(robot, session(10, 2));
  CHECK(r.result.aborted);
  CHECK(robot.starts.size() == 4);  // T T E, then the refused one
  CHECK(r.result.training_episodes == 2);
  CHECK(r.result.evaluations == 1);
}

TEST_CASE("a robot that never gives a pose ends the session") {
  qrecover_test::ToyRobot robot;
  robot.sensor = [](std::size_t, const qrecover::Pose2D&) -> std::optional<qrecover::Pose2D> {
    return std::nullopt;
  };
  const Run r = run(robot, session(10, 2));
  CHECK(r.result.aborted);
  CHECK(robot.starts.size() == 1);
  CHECK(r.result.training_episodes == 0);
  CHECK(robot.current_command() == qrecover::stop_command);
}

TEST_CASE("the caller's record buffer holds the last episode") {
  auto trainer = qrecover::seed::optimized_trainer(1);
  ScriptedRobot robot({false});
  EpisodeRecord record;
  qrecover::run_session(trainer, robot, line, session(2, 2), record, [](const EpisodeRecord&) {});
  CHECK(record.summary.mode == EpisodeMode::evaluate);
  CHECK(record.summary.index == 2);
  CHECK_FALSE(record.summary.passed);
}

TEST_CASE("SessionParams rejects zero training episodes") {
  auto trainer = qrecover::seed::optimized_trainer(1);
  ScriptedRobot robot({});
  const std::string msg = qrecover_test::message_of<qrecover::InvalidParameter>([&] {
    qrecover::run_session(trainer, robot, line, session(0, 2), [](const EpisodeRecord&) {});
  });
  CHECK_THAT(msg, Contains("SessionParams.training_episodes = 0"));
  CHECK(robot.modes.empty());
}
