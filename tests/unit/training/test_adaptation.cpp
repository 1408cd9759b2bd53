#include <qrecover/geometry/path.hpp>
#include <qrecover/training/adaptation.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::AdaptationParams;
using qrecover::ChangeSignal;
using qrecover::EpisodeMode;
using qrecover::WindowLevel;

namespace {

const qrecover::StraightLine line({0.0, 0.0}, 0.0);

template <class F>
std::string invalid(F&& f) {
  return qrecover_test::message_of<qrecover::InvalidParameter>(std::forward<F>(f));
}

AdaptationParams td_detector() {
  AdaptationParams p;
  p.signal = ChangeSignal::td_error;
  return p;
}

// best's learner on the seed's table: count bonus on optimistic values, visit-count alpha,
// the combined-angle reward.
using Best = qrecover::Components<qrecover::SeedActionSet, qrecover::CountBonusExplorer,
                                  qrecover::VisitCountRate, qrecover::CombinedAngleReward>;

qrecover::TrainerParams best_params(const AdaptationParams& adaptation) {
  qrecover::TrainerParams p;
  p.learning.gamma = 0.5;
  p.exploit_tried_only = true;
  p.adaptation = adaptation;
  p.seed = 3;
  return p;
}

qrecover_test::ToyRobot biased(double deg_s) {
  qrecover_test::ToyRobotParams p;
  p.bias_rad_s = qrecover::deg_to_rad(deg_s);
  return qrecover_test::ToyRobot(p);
}

/// Trains `episodes` episodes on `robot`; the total visits of the table before the last one.
template <class T>
std::uint64_t train(T& trainer, qrecover_test::ToyRobot& robot, std::size_t episodes) {
  qrecover::EpisodeRecord record;
  std::uint64_t before_last = 0;
  for (std::size_t i = 0; i < episodes; ++i) {
    before_last = trainer.table().total_visits();
    trainer.run_episode(robot, line, EpisodeMode::train, record);
  }
  return before_last;
}

template <class T>
double greedy_rms(T& trainer, qrecover_test::ToyRobot& robot) {
  qrecover::EpisodeRecord record;
  trainer.run_episode(robot, line, EpisodeMode::evaluate, record);
  return qrecover::evaluation_rms_m(record.summary);
}

}  // namespace

TEST_CASE("the window level: a full window sets it, a mean far above it is a change") {
  WindowLevel w(4);
  CHECK(std::isinf(w.level()));
  for (int i = 0; i < 3; ++i) {
    CHECK_FALSE(w.add(1.0, 3.0));  // not full yet: nothing is known
  }
  CHECK(std::isinf(w.level()));
  CHECK_FALSE(w.add(1.0, 3.0));
  CHECK(w.level() == 1.0);
  CHECK_FALSE(w.add(5.0, 3.0));  // mean 2
  CHECK_FALSE(w.add(5.0, 3.0));  // mean 3: not above 3 x 1
  CHECK(w.add(5.0, 3.0));        // mean 4
  CHECK(w.level() == 1.0);       // a change does not move the level
  w.restart();
  CHECK(std::isinf(w.level()));
  CHECK_FALSE(w.add(9.0, 3.0));
}

TEST_CASE("the level is the lowest window mean: slow improvement never alarms") {
  WindowLevel w(5);
  bool alarm = false;
  for (int i = 0; i < 200; ++i) {
    alarm = alarm || w.add(10.0 * std::exp(-0.05 * i), 3.0);
  }
  CHECK_FALSE(alarm);
  CHECK(w.level() < 0.01 * 10.0);
}

TEST_CASE("adaptation parameters are validated, naming the field") {
  AdaptationParams p = td_detector();
  p.window_steps = 0;
  CHECK_THAT(invalid([&] { p.validate(); }), Contains("AdaptationParams.window_steps"));
  p = td_detector();
  p.threshold = 1.0;
  CHECK_THAT(invalid([&] { p.validate(); }), Contains("AdaptationParams.threshold"));
  p = td_detector();
  p.keep_visits = 1.5;
  CHECK_THAT(invalid([&] { p.validate(); }), Contains("AdaptationParams.keep_visits"));
  p = td_detector();
  p.keep_values = -0.1;
  CHECK_THAT(invalid([&] { p.validate(); }), Contains("AdaptationParams.keep_values"));
  qrecover::TrainerParams t;
  t.adaptation.threshold = std::nan("");
  CHECK_THAT(invalid([&] { t.validate(); }), Contains("AdaptationParams.threshold"));
}

TEST_CASE("re-opening scales the visits and moves the values toward the initial value") {
  qrecover::SeedQTable table;
  table.set_visits(2, 3, 11);
  table.set_value(2, 3, -4.0);
  table.set_value(5, 1, -10.0);
  AdaptationParams p = td_detector();
  p.keep_visits = 0.5;
  p.keep_values = 0.25;
  qrecover::Adaptation(p).reopen(table, -2.0);
  CHECK(table.visits(2, 3) == 5);                  // floor(11 x 0.5)
  CHECK(table.value(2, 3) == Approx(-2.5));        // -2 + 0.25 x (-4 + 2)
  CHECK(table.value(5, 1) == Approx(-4.0));        // -2 + 0.25 x (-10 + 2)
  CHECK(table.value(0, 0) == Approx(-2.0 + 0.5));  // 0 moves to -2 + 0.25 x 2
  p.keep_visits = 1.0;
  p.keep_values = 1.0;
  qrecover::Adaptation(p).reopen(table, -2.0);  // the detector alone: the table stays
  CHECK(table.visits(2, 3) == 5);
  CHECK(table.value(2, 3) == Approx(-2.5));
}

TEST_CASE(
    "a sign change of the damage is detected within its first episode and re-opens "
    "learning") {
  qrecover::Trainer<Best> trainer(best_params(td_detector()));
  auto before = biased(-10.0);
  train(trainer, before, 12);
  CHECK(trainer.adaptation().detections() == 0);  // a learnt, unchanged damage: no alarm
  const std::uint64_t learnt = trainer.table().total_visits();
  auto after = biased(12.0);
  train(trainer, after, 1);
  REQUIRE(trainer.adaptation().detections() >= 1);
  CHECK(trainer.adaptation().first_in_episode().training_episode == 13);
  CHECK(trainer.adaptation().first_in_episode().step < 30);
  CHECK(trainer.table().total_visits() < learnt);  // the counts were forgotten
}

TEST_CASE("re-opening also scales the directed explorer's transition counts") {
  using Directed = qrecover::Components<qrecover::SeedActionSet, qrecover::DirectedExplorer,
                                        qrecover::VisitCountRate, qrecover::CombinedAngleReward>;
  AdaptationParams p = td_detector();
  p.keep_visits = 0.25;
  qrecover::Trainer<Directed> trainer(best_params(p));
  auto robot = biased(-10.0);
  train(trainer, robot, 3);
  std::uint64_t before = 0;
  for (std::size_t a = 0; a < trainer.table().actions(); ++a) {
    before += trainer.explorer().tried(4, a);
  }
  REQUIRE(before >= 8);
  trainer.reopen_learning();
  std::uint64_t after = 0;
  for (std::size_t a = 0; a < trainer.table().actions(); ++a) {
    after += trainer.explorer().tried(4, a);
  }
  CHECK(after <= before / 4);  // each count floored
  CHECK(after > 0);            // scaled, not forgotten
}

TEST_CASE("without re-opening the old table keeps tracking worse than a re-opened one") {
  AdaptationParams off;
  qrecover::Trainer<Best> stale(best_params(off));
  qrecover::Trainer<Best> reopened(best_params(td_detector()));
  for (auto* t : {&stale, &reopened}) {
    auto before = biased(-10.0);
    train(*t, before, 12);
    auto after = biased(12.0);
    train(*t, after, 12);
  }
  auto after = biased(12.0);
  const double stale_rms = greedy_rms(stale, after);
  const double reopened_rms = greedy_rms(reopened, after);
  CHECK(stale.adaptation().detections() == 0);
  CHECK(reopened_rms < 0.5 * stale_rms);
}

TEST_CASE("the session reports the detection delay and re-opens when told of the change") {
  qrecover::SessionParams session;
  session.episodes = 3;
  session.eval_every = 0;
  session.damage_change_after = 2;
  SECTION("told: the counts before the change are forgotten") {
    session.reopen_at_change = true;
    AdaptationParams told;  // no detector
    qrecover::Trainer<Best> trainer(best_params(told));
    auto robot = biased(-10.0);
    qrecover::EpisodeRecord record;
    std::size_t last_learned = 0;
    qrecover::run_session(
        trainer, robot, line, session, record,
        [&](const qrecover::SessionEvent& e) { last_learned = e.record.summary.learned_steps; });
    CHECK(trainer.table().total_visits() == last_learned);
  }
  SECTION("detected: in the first episode after the change") {
    qrecover::Trainer<Best> trainer(best_params(td_detector()));
    auto early = biased(-10.0);
    auto late = biased(12.0);
    qrecover::EpisodeRecord record;
    // The damage changes after two episodes: a robot that switches bias at its third start.
    struct Switching {
      qrecover_test::ToyRobot& a;
      qrecover_test::ToyRobot& b;
      std::size_t starts = 0;
      qrecover_test::ToyRobot& now() { return starts > 2 ? b : a; }
      std::optional<qrecover::Pose2D> pose() { return now().pose(); }
      void command(const qrecover::VelocityCommand& c) { now().command(c); }
      bool wait_for_tick() { return now().wait_for_tick(); }
      bool begin_episode(const qrecover::EpisodeStart& s) {
        ++starts;
        return now().begin_episode(s);
      }
    } robot{early, late};
    session.episodes = 4;
    // What a program prints after each episode (qrecover-sim train, the ROS node).
    std::vector<std::optional<std::string>> lines;
    std::vector<std::size_t> counts;
    std::vector<std::optional<qrecover::ChangeDetection>> found;
    const qrecover::SessionResult r = qrecover::run_session(
        trainer, robot, line, session, record, [&](const qrecover::SessionEvent& e) {
          lines.push_back(qrecover::detection_line(e.session));
          counts.push_back(e.session.episode_detections);
          found.push_back(e.session.episode_detection);
        });
    REQUIRE(lines.size() == 4);
    CHECK(!lines[0]);
    CHECK(!lines[1]);
    REQUIRE(lines[2]);
    CHECK(counts[2] >= 1);
    REQUIRE(found[2]);
    CHECK(found[2]->training_episode == 3);
    CHECK_THAT(*lines[2], Contains(fmt::format(
                              "damage change detected in training episode 3 at step {}: learning "
                              "re-opened; {} training steps after the change (training episode 1 "
                              "after it)",
                              found[2]->step, found[2]->step + 1)));
    CHECK(lines[3].has_value() == found[3].has_value());
    // A later detection, if any, is not the first after the change: no delay.
    CHECK((!lines[3] || lines[3]->find("after the change") == std::string::npos));
    CHECK(r.detections_before_change == 0);
    REQUIRE(r.detect_episodes.has_value());
    CHECK(*r.detect_episodes == 1);
    REQUIRE(r.detect_steps.has_value());
    CHECK(*r.detect_steps == trainer.adaptation().first_in_episode().step + 1);
    CHECK(r.detections >= 1);
  }
  SECTION("refused without a change to be told of") {
    session.damage_change_after.reset();
    session.reopen_at_change = true;
    CHECK_THAT(invalid([&] { session.validate(); }), Contains("SessionParams.reopen_at_change"));
  }
}
