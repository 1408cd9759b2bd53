// The trainer: what it drives, learns and records, and its repeatability.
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

TEST_CASE("the trainer drives the biased robot, learns, and stops at 4 m") {
  auto trainer = qrecover::presets::optimized_trainer(1);
  ToyRobot robot;
  const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
  const auto& s = record.summary;

  REQUIRE(s.end == EpisodeEnd::terminated);
  CHECK(s.abort_reason == AbortReason::none);
  CHECK(s.mode == EpisodeMode::train);
  CHECK(s.index == 0);
  CHECK(s.training_episodes_before == 0);
  CHECK(trainer.training_episodes() == 1);
  CHECK(trainer.episodes_started() == 1);
  REQUIRE(s.steps == record.steps.size());
  CHECK(s.steps > 20);  // 4 m at 0.04 m per tick needs at least 100 ticks; sanity only
  CHECK(s.stale_ticks == 0);
  CHECK(robot.total_ticks == s.steps);

  // It stops at the first step that reaches 4 m.
  CHECK(s.progress_m >= 4.0);
  CHECK(record.steps.back().progress >= 4.0);
  for (std::size_t i = 0; i + 1 < record.steps.size(); ++i) {
    REQUIRE(record.steps[i].progress < 4.0);
  }
  CHECK(record.steps.back().pose.x == robot.true_pose().x);
  CHECK(s.start_pose.x == 0.0);
  CHECK(s.start_pose.yaw == 0.0);

  // Every decision was commanded at its tick; the last command is the zero command.
  REQUIRE(robot.commands.size() == s.steps + 1);
  for (std::size_t i = 0; i < s.steps; ++i) {
    const StepRecord& step = record.steps[i];
    INFO("step " << i);
    REQUIRE(step.step == i);
    REQUIRE(robot.commands[i].tick == i);
    REQUIRE(robot.commands[i].command == trainer.actions()[step.action]);
    // the record describes the pose the robot reported
    const qrecover::PathError e = line.project(step.pose);
    REQUIRE(step.cross_track == e.cross_track);
    REQUIRE(step.progress == e.progress);
    REQUIRE(step.combined_angle == qrecover::CombinedAngle{}(e));
    REQUIRE(step.learned == !step.guarded);
  }
  require_stopped(robot);

  // It learned from every unguarded step, and from nothing else.
  CHECK(s.learned_steps + s.guarded_steps == s.steps);
  CHECK(s.learned_steps > 0);
  CHECK(trainer.table().total_visits() == s.learned_steps);
  CHECK(trainer.table().values().cwiseAbs().maxCoeff() > 0.0);
  double total = 0.0;
  for (const StepRecord& step : record.steps) {
    total += step.reward;
  }
  CHECK(s.total_reward == Approx(total));
}

TEST_CASE("the trainer learns exactly the recorded transitions; only the goal is terminal") {
  SECTION("episodes that reach the goal") {
    auto trainer = qrecover::presets::optimized_trainer(5);
    ToyRobot robot;
    qrecover::SeedQTable replica;
    for (int episode = 0; episode < 6; ++episode) {
      const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
      REQUIRE(record.summary.end == EpisodeEnd::terminated);
      replay(trainer, record, replica, true);
      REQUIRE(replica.values() == trainer.table().values());
      REQUIRE(replica.visit_counts() == trainer.table().visit_counts());
    }
  }
  SECTION("episodes cut by the step cap still bootstrap their last transition") {
    TrainerParams p = optimized_params(6);
    p.max_steps = 15;
    p.control_period_s = 2.0;  // declared slower than the robot: the cap could reach the goal
    auto trainer = optimized(p);
    ToyRobot robot;
    qrecover::SeedQTable replica;
    bool terminal_would_differ = false;
    for (int episode = 0; episode < 6; ++episode) {
      const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
      REQUIRE(record.summary.end == EpisodeEnd::truncated);
      REQUIRE(record.summary.steps == 15);
      qrecover::SeedQTable wrong = replica;
      replay(trainer, record, replica, false);
      replay(trainer, record, wrong, true);
      REQUIRE(replica.values() == trainer.table().values());
      terminal_would_differ = terminal_would_differ || wrong.values() != trainer.table().values();
    }
    // the test could tell a terminal last step from a bootstrapped one
    CHECK(terminal_would_differ);
  }
}

TEST_CASE("a step cap gives a truncated episode") {
  TrainerParams p = optimized_params(2);
  p.max_steps = 10;
  p.control_period_s = 2.0;  // in theory 10 steps reach 4 m; the robot is slower than declared
  auto trainer = optimized(p);
  ToyRobot robot;
  const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
  CHECK(record.summary.end == EpisodeEnd::truncated);
  CHECK(record.summary.abort_reason == AbortReason::none);
  CHECK(record.summary.steps == 10);
  CHECK(record.summary.progress_m < 4.0);
  CHECK_FALSE(record.summary.passed);
  CHECK(robot.total_ticks == 10);
  require_stopped(robot);
}

TEST_CASE(
    "reaching the goal on the very last allowed step is terminated, one step less truncated") {
  auto probe = qrecover::presets::optimized_trainer(2);
  ToyRobot robot;
  const std::size_t needed = probe.run_episode(robot, line, EpisodeMode::train).summary.steps;
  TrainerParams p = optimized_params(2);
  p.max_steps = needed;
  auto exact = optimized(p);
  ToyRobot r1;
  const EpisodeRecord reached = exact.run_episode(r1, line, EpisodeMode::train);
  CHECK(reached.summary.end == EpisodeEnd::terminated);
  CHECK(reached.summary.steps == needed);
  p.max_steps = needed - 1;
  auto short_cap = optimized(p);
  ToyRobot r2;
  const EpisodeRecord cut = short_cap.run_episode(r2, line, EpisodeMode::train);
  CHECK(cut.summary.end == EpisodeEnd::truncated);
  CHECK(cut.summary.steps == needed - 1);
}

TEST_CASE("the goal is the end of a path shorter than the episode length") {
  const qrecover::Polyline short_path({{0.0, 0.0}, {2.0, 0.0}});
  TrainerParams p = optimized_params(3);
  p.pass.window_m = 1.5;  // the pass window must fit on the path
  auto trainer = optimized(p);
  ToyRobot robot;
  const EpisodeRecord record = trainer.run_episode(robot, short_path, EpisodeMode::train);
  REQUIRE(record.summary.end == EpisodeEnd::terminated);
  CHECK(record.steps.back().progress >= 2.0);
  CHECK(record.steps.back().progress < 2.2);
  for (std::size_t i = 0; i + 1 < record.steps.size(); ++i) {
    REQUIRE(record.steps[i].progress < 2.0);
  }
}

TEST_CASE("evaluate mode never changes the table and acts greedily") {
  auto trainer = qrecover::presets::optimized_trainer(12);
  ToyRobot robot;
  for (int i = 0; i < 3; ++i) {
    trainer.run_episode(robot, line, EpisodeMode::train);
  }
  const auto values = trainer.table().values();
  const auto visits = trainer.table().visit_counts();
  const std::size_t trained = trainer.training_episodes();
  for (const double start_yaw_deg : {0.0, 60.0, -60.0}) {
    ToyRobot tilted(
        {0.2, qrecover::deg_to_rad(-10.0), {0.0, 0.0, qrecover::deg_to_rad(start_yaw_deg)}});
    const EpisodeRecord record = trainer.run_episode(tilted, line, EpisodeMode::evaluate);
    INFO("start yaw " << start_yaw_deg);
    CHECK(record.summary.mode == EpisodeMode::evaluate);
    CHECK(record.summary.learned_steps == 0);
    CHECK(record.summary.training_episodes_before == trained);
    for (const StepRecord& s : record.steps) {
      REQUIRE_FALSE(s.learned);
      if (!s.guarded) {
        REQUIRE(trainer.table().value(s.state, s.action) == trainer.table().max_value(s.state));
      }
    }
    CHECK(trainer.table().values() == values);
    CHECK(trainer.table().visit_counts() == visits);
    CHECK(trainer.training_episodes() == trained);
  }
}

TEST_CASE("guarded steps follow the guard's rule and are not learned from") {
  for (const double start_yaw_deg : {60.0, -60.0}) {
    INFO("start yaw " << start_yaw_deg);
    auto trainer = qrecover::presets::optimized_trainer(13);
    ToyRobot robot(
        {0.2, qrecover::deg_to_rad(-10.0), {0.0, 0.0, qrecover::deg_to_rad(start_yaw_deg)}});
    for (const EpisodeMode mode : {EpisodeMode::train, EpisodeMode::evaluate}) {
      const auto visits_before = trainer.table().visit_counts();
      const EpisodeRecord record = trainer.run_episode(robot, line, mode);
      const std::vector<bool> expected = guard_rule(record, 10);
      std::size_t guarded = 0;
      for (std::size_t i = 0; i < record.steps.size(); ++i) {
        const StepRecord& s = record.steps[i];
        INFO("step " << i << " state " << s.state);
        REQUIRE(s.guarded == expected[i]);
        if (s.guarded) {
          ++guarded;
          REQUIRE_FALSE(s.learned);
          REQUIRE(s.action == (s.state == 0 ? trainer.actions().most_clockwise()
                                            : trainer.actions().most_counter_clockwise()));
        }
      }
      CHECK(guarded > 0);  // it started 60 deg off: in an extreme bin for more than 3 steps
      CHECK(record.summary.guarded_steps == guarded);
      // visit counts grew by exactly the learned (state, action) pairs
      auto expected_visits = visits_before;
      for (const StepRecord& s : record.steps) {
        if (s.learned) {
          ++expected_visits(static_cast<Eigen::Index>(s.state),
                            static_cast<Eigen::Index>(s.action));
        }
      }
      CHECK(trainer.table().visit_counts() == expected_visits);
    }
  }
}

TEST_CASE("with the guard disabled no step is guarded") {
  TrainerParams p = optimized_params(13);
  p.guard.enabled = false;
  auto trainer = optimized(p);
  ToyRobot robot({0.2, qrecover::deg_to_rad(-10.0), {0.0, 0.0, qrecover::deg_to_rad(60.0)}});
  const EpisodeRecord record = trainer.run_episode(robot, line, EpisodeMode::train);
  CHECK(record.summary.guarded_steps == 0);
  CHECK(record.summary.learned_steps == record.summary.steps);
}

TEST_CASE("the schedules see the training episodes completed before, and visits before update") {
  using Calls = std::vector<std::pair<std::size_t, std::uint64_t>>;
  struct RecordingRate {
    std::shared_ptr<Calls> calls = std::make_shared<Calls>();
    void validate() const {}
    double alpha(std::size_t episode, std::uint64_t visits) const {
      calls->emplace_back(episode, visits);
      return 0.5;
    }
  };
  RecordingRate rate;
  const std::shared_ptr<Calls> calls = rate.calls;
  struct Recording : qrecover::DefaultComponents {
    using Rate = RecordingRate;
  };
  qrecover::Trainer<Recording> trainer(optimized_params(14), qrecover::seed_actions(), {}, rate);
  ToyRobot robot;
  std::vector<EpisodeRecord> records;
  for (const EpisodeMode mode :
       {EpisodeMode::train, EpisodeMode::evaluate, EpisodeMode::train, EpisodeMode::train}) {
    records.push_back(trainer.run_episode(robot, line, mode));
  }
  // one alpha per learned step: episodes 0, (evaluation: none), 1, 2
  std::vector<std::size_t> expected_episode;
  qrecover::SeedQTable counts;
  std::vector<std::uint64_t> expected_visits;
  for (const EpisodeRecord& r : records) {
    for (const StepRecord& s : r.steps) {
      if (s.learned) {
        expected_episode.push_back(
            r.summary.mode == EpisodeMode::train ? r.summary.training_episodes_before : 999);
        expected_visits.push_back(counts.record_visit(s.state, s.action));
      }
    }
  }
  REQUIRE(calls->size() == expected_episode.size());
  CHECK(records[0].summary.training_episodes_before == 0);
  CHECK(records[1].summary.training_episodes_before == 1);
  CHECK(records[2].summary.training_episodes_before == 1);
  CHECK(records[3].summary.training_episodes_before == 2);
  for (std::size_t i = 0; i < calls->size(); ++i) {
    INFO("update " << i);
    REQUIRE((*calls)[i].first == expected_episode[i]);
    REQUIRE((*calls)[i].second == expected_visits[i]);
  }
}

TEST_CASE("the same seed gives the identical episodes; another seed does not") {
  const auto run = [](std::uint64_t seed) {
    auto trainer = qrecover::presets::optimized_trainer(seed);
    ToyRobot robot;
    std::vector<EpisodeRecord> out;
    for (const EpisodeMode mode :
         {EpisodeMode::train, EpisodeMode::train, EpisodeMode::evaluate, EpisodeMode::train}) {
      out.push_back(trainer.run_episode(robot, line, mode));
    }
    return out;
  };
  const auto a = run(21);
  const auto b = run(21);
  const auto c = run(22);
  REQUIRE(a.size() == b.size());
  for (std::size_t e = 0; e < a.size(); ++e) {
    INFO("episode " << e);
    REQUIRE(a[e].summary.steps == b[e].summary.steps);
    REQUIRE(a[e].summary.total_reward == b[e].summary.total_reward);
    REQUIRE(a[e].steps.size() == b[e].steps.size());
    for (std::size_t i = 0; i < a[e].steps.size(); ++i) {
      const StepRecord& x = a[e].steps[i];
      const StepRecord& y = b[e].steps[i];
      REQUIRE(x.action == y.action);
      REQUIRE(x.state == y.state);
      REQUIRE(x.reward == y.reward);
      REQUIRE(x.pose.x == y.pose.x);
      REQUIRE(x.pose.y == y.pose.y);
      REQUIRE(x.pose.yaw == y.pose.yaw);
    }
  }
  bool differs = a[0].steps.size() != c[0].steps.size();
  for (std::size_t i = 0; !differs && i < a[0].steps.size(); ++i) {
    differs = a[0].steps[i].action != c[0].steps[i].action;
  }
  CHECK(differs);
}

TEST_CASE("without step recording the summary is the same and no steps are kept") {
  TrainerParams p = optimized_params(15);
  auto recording = optimized(p);
  p.record_steps = false;
  auto silent = optimized(p);
  ToyRobot r1;
  ToyRobot r2;
  EpisodeRecord a;
  EpisodeRecord b;
  for (int i = 0; i < 3; ++i) {
    recording.run_episode(r1, line, EpisodeMode::train, a);
    silent.run_episode(r2, line, EpisodeMode::train, b);
    CHECK(b.steps.empty());
    CHECK(a.summary.steps == b.summary.steps);
    CHECK(a.summary.total_reward == b.summary.total_reward);
    CHECK(a.summary.rms_cross_track_m == b.summary.rms_cross_track_m);
    CHECK(a.summary.window_max_abs_cross_track_m == b.summary.window_max_abs_cross_track_m);
  }
  CHECK(recording.table().values() == silent.table().values());
}

TEST_CASE("act() drives the learned policy in one's own control loop, as an evaluation does") {
  auto trainer = qrecover::presets::optimized_trainer(5);
  ToyRobot robot;
  for (int i = 0; i < 4; ++i) {
    trainer.run_episode(robot, line, EpisodeMode::train);
  }
  // A greedy evaluation and a hand-written loop around act() command the same, step by step.
  auto twin = trainer;  // same table, same generator state
  std::vector<qrecover::VelocityCommand> evaluated;
  EpisodeRecord record;
  trainer.run_episode(robot, line, EpisodeMode::evaluate, record,
                      [&](const qrecover::StepEvent& e) { evaluated.push_back(e.command); });
  ToyRobot own;
  own.begin_episode({});
  twin.begin_acting();
  std::vector<qrecover::VelocityCommand> acted;
  while (acted.size() < evaluated.size()) {
    const qrecover::VelocityCommand cmd = twin.act(*own.pose(), line);
    acted.push_back(cmd);
    own.command(cmd);
    own.wait_for_tick();
  }
  CHECK(acted == evaluated);
  CHECK_THROWS_AS(twin.act({std::nan(""), 0.0, 0.0}, line), qrecover::InvalidInput);
}

TEST_CASE("the trainer sizes a directed explorer and shows it every transition it learns from") {
  struct Directed : qrecover::DefaultComponents {
    using Explorer = qrecover::DirectedExplorer;
  };
  qrecover::Trainer<Directed> trainer(qrecover::TrainerParams{}, qrecover::seed_actions(),
                                      qrecover::DirectedExplorer{1.0});
  ToyRobot robot;
  const qrecover::EpisodeRecord r = trainer.run_episode(robot, line, EpisodeMode::train);
  REQUIRE(r.summary.learned_steps > 10);
  std::uint64_t observed = 0;
  for (std::size_t s = 0; s < trainer.table().states(); ++s) {
    for (std::size_t a = 0; a < trainer.table().actions(); ++a) {
      observed += trainer.explorer().tried(s, a);
      REQUIRE(trainer.explorer().tried(s, a) == trainer.table().visits(s, a));
    }
  }
  CHECK(observed == r.summary.learned_steps);
}

TEST_CASE("a pose gap drops the decisions still waiting for a delayed reward") {
  qrecover::TrainerParams p;
  p.latency_s = 0.4;  // two periods: each decision waits two steps for its measurement
  p.guard.enabled = false;
  qrecover::Trainer<> trainer(p);
  ToyRobot robot;
  robot.sensor = losing_pose(20, 23, false);
  std::vector<bool> learned;
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, line, EpisodeMode::train, record,
                      [&](const qrecover::StepEvent& e) { learned.push_back(e.learned); });
  REQUIRE(record.summary.stale_ticks > 0);
  // The first two steps of the episode and of the run after the gap have no measured decision
  // to credit: the ones before the gap were made on poses the gap broke off.
  std::size_t unlearned = 0;
  for (const bool l : learned) {
    unlearned += l ? 0U : 1U;
  }
  CHECK(unlearned == 4);
  CHECK(record.summary.learned_steps == learned.size() - 4);
}

namespace {
/// A ToyRobot whose episodes go on from where the last one left it, still moving (a closed
/// route driven lap after lap) when `says_in_motion`; it says so through in_motion().
struct ContinuingRobot : ToyRobot {
  bool says_in_motion = true;
  bool begin_episode(const qrecover::EpisodeStart& start) {
    starts.push_back(start);
    return true;
  }
  bool in_motion() const noexcept { return says_in_motion; }
};

/// The first observation of a second episode on `robot`, a trainer told a latency of one
/// period; and the last command of the first episode that moved the robot.
std::pair<qrecover::Observation, qrecover::VelocityCommand> second_start(ContinuingRobot& robot) {
  qrecover::TrainerParams p;
  p.latency_s = 0.2;  // one period: the last command still acts as the next episode begins
  p.episode_length_m = 1.0;
  qrecover::Trainer<> trainer(p);
  trainer.run_episode(robot, line, EpisodeMode::train);
  REQUIRE(robot.commands.size() >= 2);
  const qrecover::VelocityCommand last = robot.commands[robot.commands.size() - 2].command;
  std::optional<qrecover::Observation> first;
  EpisodeRecord record;
  trainer.run_episode(robot, line, EpisodeMode::train, record, [&](const qrecover::StepEvent& e) {
    if (!first) {
      first = e.observation;
    }
  });
  REQUIRE(first);
  return {*first, last};
}
}  // namespace

TEST_CASE("an episode that goes on from the last one's motion is predicted from its commands") {
  // Told the robot is still moving, the trainer predicts the first state through the last
  // episode's command in flight; told nothing, it starts at rest (the pose as it is).
  const qrecover::CombinedAngle angle;
  ContinuingRobot moving;
  const auto [on, last] = second_start(moving);
  REQUIRE(last.linear > 0.0);
  const Pose2D predicted = qrecover_test::unicycle_step(on.pose, last.linear, last.angular, 0.2);
  CHECK(on.combined_angle == Approx(angle(line.project(predicted))).margin(1e-9));

  ContinuingRobot unsaid;
  unsaid.says_in_motion = false;
  const auto [at_rest, unused] = second_start(unsaid);
  CHECK(at_rest.combined_angle == Approx(angle(at_rest.error)).margin(1e-9));
}
