#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/path.hpp>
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
  p.episodes = training;
  p.eval_every = eval_every;
  p.stop_after_passes = stop_when_passed ? 1 : 0;
  return p;
}

/// Runs a session on a scripted robot and keeps every episode the callback saw.
struct Run {
  SessionResult result;
  std::vector<EpisodeMode> seen;
  std::vector<bool> passed;
  std::vector<qrecover::EpisodeRole> roles;
  std::size_t passes_in_a_row = 0;  ///< the trainer's, at the end
};

template <class Robot>
Run run(Robot& robot, const SessionParams& params) {
  auto trainer = qrecover::presets::optimized_trainer(1);
  Run r;
  r.result =
      qrecover::run_session(trainer, robot, line, params, [&](const qrecover::SessionEvent& e) {
        r.seen.push_back(e.record.summary.mode);
        r.passed.push_back(e.record.summary.passed);
        r.roles.push_back(e.role);
      });
  r.passes_in_a_row = trainer.passes_in_a_row();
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
  auto trainer = qrecover::presets::optimized_trainer(1);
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
  CHECK(r.result.final_passed());
  CHECK_FALSE(r.result.aborted());
  CHECK(robot.last_command == qrecover::stop_command);
}

TEST_CASE("how far the robot left the path: the first training episode, all training, all") {
  ScriptedRobot robot({false, true});  // the failing evaluation runs 10 cm beside the line
  robot.training_offsets_m = {0.03, -0.08, 0.02, 0.01};
  const Run r = run(robot, session(4, 2));
  REQUIRE(r.result.first_training_max_cross_track_m.has_value());
  CHECK(*r.result.first_training_max_cross_track_m == Approx(0.03));
  CHECK(r.result.training_max_cross_track_m == Approx(0.08));
  CHECK(r.result.max_cross_track_m == Approx(0.10));

  ScriptedRobot never_trained({true});
  SessionParams evaluate_only = session(1, 1);
  evaluate_only.evaluate_only = true;
  const Run only_evaluated = run(never_trained, evaluate_only);
  CHECK_FALSE(only_evaluated.result.first_training_max_cross_track_m.has_value());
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
  CHECK_FALSE(r.result.final_passed());
}

TEST_CASE("failures before the first pass are not forgetting; never passing leaves it unset") {
  ScriptedRobot never({false, false, false, false});
  const Run r = run(never, session(8, 2));
  CHECK(r.result.evaluations == 4);
  CHECK(r.result.passed_evaluations == 0);
  CHECK_FALSE(r.result.episodes_to_learn.has_value());
  CHECK(r.result.failed_after_learning == 0);
  CHECK_FALSE(r.result.final_passed());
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
  CHECK_FALSE(r.result.aborted());
}

TEST_CASE("episodes_to_learn counts the trainer's training episodes, also earlier ones") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  trainer.set_training_episodes(10);  // resumed from a saved table
  ScriptedRobot robot({true});
  const SessionResult r = qrecover::run_session(trainer, robot, line, session(2, 2),
                                                [](const qrecover::SessionEvent&) {});
  CHECK(r.training_episodes == 2);
  REQUIRE(r.episodes_to_learn.has_value());
  CHECK(*r.episodes_to_learn == 12);
}

TEST_CASE("a callback returning false stops the session") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ScriptedRobot robot({true, true});
  int calls = 0;
  const SessionResult r =
      qrecover::run_session(trainer, robot, line, session(10, 2),
                            [&](const qrecover::SessionEvent&) { return ++calls < 3; });
  CHECK(calls == 3);  // train, train, evaluate
  CHECK(r.aborted());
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
    CHECK(r.result.aborted());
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
    CHECK(r.result.aborted());
    CHECK(robot.modes.size() == 6);
    CHECK(r.result.training_episodes == 4);
    CHECK(r.result.evaluations == 1);
    CHECK(r.result.passed_evaluations == 1);
    CHECK(r.result.failed_after_learning == 0);
    CHECK(r.result.final_passed());
  }
}

TEST_CASE("a robot that refuses an episode ends the session") {
  qrecover_test::ToyRobot robot;
  robot.refuse_from_episode = 3;
  const Run r = run(robot, session(10, 2));
  CHECK(r.result.aborted());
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
  CHECK(r.result.aborted());
  CHECK(robot.starts.size() == 1);
  CHECK(r.result.training_episodes == 0);
  CHECK(robot.current_command() == qrecover::stop_command);
}

TEST_CASE("the caller's record buffer holds the last episode") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ScriptedRobot robot({false});
  EpisodeRecord record;
  qrecover::run_session(trainer, robot, line, session(2, 2), record,
                        [](const qrecover::SessionEvent&) {});
  CHECK(record.summary.mode == EpisodeMode::evaluate);
  CHECK(record.summary.index == 2);
  CHECK_FALSE(record.summary.passed);
}

TEST_CASE("SessionParams rejects an empty budget") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ScriptedRobot robot({});
  const std::string msg = qrecover_test::message_of<qrecover::InvalidParameter>([&] {
    qrecover::run_session(trainer, robot, line, session(0, 2),
                          [](const qrecover::SessionEvent&) {});
  });
  CHECK_THAT(msg, Contains("SessionParams.episodes = 0"));
  CHECK(robot.modes.empty());
}

TEST_CASE("evaluate_first and evaluate_last add the untrained and the final evaluations") {
  ScriptedRobot robot({false, false, true, true});
  SessionParams p = session(5, 2);
  p.evaluate_first = true;
  p.evaluate_last = true;
  const Run r = run(robot, p);
  using qrecover::EpisodeRole;
  const std::vector<EpisodeRole> roles = {
      EpisodeRole::first_evaluation,     EpisodeRole::training, EpisodeRole::training,
      EpisodeRole::scheduled_evaluation, EpisodeRole::training, EpisodeRole::training,
      EpisodeRole::scheduled_evaluation, EpisodeRole::training, EpisodeRole::last_evaluation};
  CHECK(r.roles == roles);
  CHECK(r.result.evaluations == 4);
  REQUIRE(r.result.episodes_to_learn.has_value());
  CHECK(*r.result.episodes_to_learn == 4);  // the untrained evaluation failed
  CHECK(r.result.final_passed());
}

TEST_CASE("evaluate_last adds nothing when an evaluation is due after the last episode") {
  ScriptedRobot robot({true});
  SessionParams p = session(4, 2);
  p.evaluate_last = true;
  const Run r = run(robot, p);
  CHECK(robot.modes == pattern(4, 2));
}

TEST_CASE("stop_after_passes K stops after K passing evaluations in a row") {
  ScriptedRobot robot({true, false, true, true, true});
  SessionParams p = session(30, 1);
  p.stop_after_passes = 2;
  const Run r = run(robot, p);
  CHECK(robot.modes == pattern(4, 1));  // pass, fail, pass, pass: stop
  CHECK(r.result.end == qrecover::SessionEnd::learned);
  CHECK(r.passes_in_a_row == 2);
  CHECK(r.result.failed_after_learning == 1);
  REQUIRE(r.result.episodes_to_learn.has_value());
  CHECK(*r.result.episodes_to_learn == 1);
}

TEST_CASE("retries_after_refusal retries a refused episode, then the session ends") {
  qrecover_test::ToyRobot robot;
  robot.refuse_from_episode = 1;  // every episode from the second on is refused
  SessionParams p = session(10, 0);
  p.retries_after_refusal = 3;
  const Run r = run(robot, p);
  CHECK(robot.starts.size() == 5);  // T, then 1 + 3 refused attempts
  CHECK(r.seen.size() == 5);        // the callback sees every attempt
  CHECK(r.result.training_episodes == 1);
  CHECK(r.result.end == qrecover::SessionEnd::robot_gone);
}

TEST_CASE("evaluate_only runs the budget as greedy evaluations and learns nothing") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ScriptedRobot robot({false, true, true});
  SessionParams p = session(3, 2);
  p.evaluate_only = true;
  const SessionResult r = qrecover::run_session(trainer, robot, line, p);
  CHECK(robot.modes == std::vector<EpisodeMode>(3, EpisodeMode::evaluate));
  CHECK(r.training_episodes == 0);
  CHECK(trainer.training_episodes() == 0);
  CHECK(trainer.table().values().isZero());
  CHECK(r.evaluations == 3);
  CHECK(r.passed_evaluations == 2);
}

TEST_CASE("after a damage change: failures are not forgetting, and the re-adaptation is counted") {
  // evaluations after training episodes 1..6; the damage changes after episode 3
  ScriptedRobot robot({true, true, true, false, false, true});
  SessionParams p = session(6, 1);
  p.damage_change_after = 3;
  const Run r = run(robot, p);
  CHECK(r.result.failed_after_learning == 0);
  CHECK_FALSE(r.result.forgot());
  REQUIRE(r.result.readapt_episodes.has_value());
  CHECK(*r.result.readapt_episodes == 3);  // passing again after episode 6 = 3 after the change
}

TEST_CASE("the step observer sees every step with what the trainer computed") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ScriptedRobot robot({true});
  EpisodeRecord record;
  std::vector<qrecover::StepRecord> seen;
  std::size_t learned_steps = 0;
  const auto on_step = [&](const qrecover::StepEvent& e) {
    CHECK(e.command == trainer.actions()[e.action]);
    CHECK(e.state.state == trainer.encoder().encode(e.observation).state);
    CHECK(e.next_state.state == trainer.encoder().encode(e.next).state);
    CHECK(e.learned == (e.mode == EpisodeMode::train && !e.guarded));
    CHECK((e.learned || e.td_error == 0.0));
    learned_steps += e.learned ? 1U : 0U;
    seen.push_back(qrecover::StepRecord{e.step, e.next.pose, e.state.state, e.action, e.reward,
                                        e.next.error.cross_track, e.next.combined_angle,
                                        e.next.error.progress, e.guarded, e.shielded, e.learned});
  };
  qrecover::run_session(trainer, robot, line, session(1, 0), record, qrecover::IgnoreEpisodes{},
                        on_step);
  REQUIRE(seen.size() == record.steps.size());
  CHECK(learned_steps == record.summary.learned_steps);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    CHECK(seen[i].state == record.steps[i].state);
    CHECK(seen[i].action == record.steps[i].action);
    CHECK(seen[i].reward == record.steps[i].reward);
    CHECK(seen[i].cross_track == record.steps[i].cross_track);
    CHECK(seen[i].guarded == record.steps[i].guarded);
  }
}
