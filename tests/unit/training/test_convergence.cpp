// ConvergenceParams: greedy training after K passing evaluations, and going back once to the best
// evaluated table when an evaluation fails.
#include <qrecover/geometry/path.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/scripted_robot.hpp"

#include <cstddef>
#include <limits>

using qrecover::EpisodeMode;
using qrecover_test::ScriptedRobot;

namespace {

const qrecover::StraightLine line({0.0, 0.0}, 0.0);

/// Least-visited, counting how often training asked it.
struct CountingExplorer : qrecover::LeastVisitedExplorer {
  std::size_t* calls = nullptr;
  template <class Table, class G>
  std::size_t choose(const Table& table, std::size_t state, G& rng) const {
    ++*calls;
    return LeastVisitedExplorer::choose(table, state, rng);
  }
};

struct Counting : qrecover::DefaultComponents {
  using Explorer = CountingExplorer;
};

}  // namespace

TEST_CASE("after K passing evaluations in a row training is greedy until one fails") {
  qrecover::TrainerParams p;
  p.convergence.greedy_after_passes = 2;
  std::size_t calls = 0;
  CountingExplorer explorer;
  explorer.calls = &calls;
  qrecover::Trainer<Counting> trainer(p, qrecover::seed_actions(), explorer);
  ScriptedRobot robot({true, true, false, true});
  const auto train_asks_explorer = [&] {
    const std::size_t before = calls;
    trainer.run_episode(robot, line, EpisodeMode::train);
    return calls > before;
  };
  CHECK(trainer.exploring());
  CHECK(train_asks_explorer());
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // pass 1
  CHECK(trainer.exploring());
  CHECK(train_asks_explorer());
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // pass 2: converged
  CHECK(trainer.passes_in_a_row() == 2);
  CHECK_FALSE(trainer.exploring());
  CHECK_FALSE(train_asks_explorer());
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // fails: explore again
  CHECK(trainer.passes_in_a_row() == 0);
  CHECK(trainer.exploring());
  CHECK(train_asks_explorer());
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // one pass is not two
  CHECK(trainer.exploring());

  SECTION("0 always explores") {
    qrecover::TrainerParams always;
    qrecover::Trainer<> plain(always);
    ScriptedRobot passing({true, true, true, true});
    for (int i = 0; i < 4; ++i) {
      plain.run_episode(passing, line, EpisodeMode::evaluate);
    }
    CHECK(plain.exploring());
  }
}

TEST_CASE("re-opening learning ends the run of passes: training explores again") {
  qrecover::TrainerParams p;
  p.convergence.greedy_after_passes = 1;
  qrecover::Trainer<> trainer(p);
  ScriptedRobot robot({true});
  trainer.run_episode(robot, line, EpisodeMode::evaluate);
  REQUIRE(trainer.passes_in_a_row() == 1);
  REQUIRE_FALSE(trainer.exploring());
  trainer.reopen_learning();
  CHECK(trainer.passes_in_a_row() == 0);
  CHECK(trainer.exploring());
}

TEST_CASE("a failed evaluation goes back to the best evaluated table, once") {
  qrecover::TrainerParams p;
  p.convergence.restore_best = true;
  qrecover::Trainer<> trainer(p);
  ScriptedRobot robot({true, false, false});
  trainer.run_episode(robot, line, EpisodeMode::train);
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // passes: kept
  const auto kept = trainer.table().values();
  const auto kept_visits = trainer.table().visit_counts();
  trainer.run_episode(robot, line, EpisodeMode::train);
  REQUIRE(trainer.table().visit_counts() != kept_visits);
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // fails: back to the kept table
  CHECK(trainer.table().values() == kept);
  CHECK(trainer.table().visit_counts() == kept_visits);
  trainer.run_episode(robot, line, EpisodeMode::train);
  trainer.run_episode(robot, line, EpisodeMode::evaluate);  // fails again: the copy is gone
  CHECK(trainer.table().visit_counts() != kept_visits);

  SECTION("off, a failure keeps what was learnt") {
    qrecover::Trainer<> plain{qrecover::TrainerParams{}};
    ScriptedRobot r({true, false});
    plain.run_episode(r, line, EpisodeMode::train);
    plain.run_episode(r, line, EpisodeMode::evaluate);
    const auto before = plain.table().visit_counts();
    plain.run_episode(r, line, EpisodeMode::train);
    const auto trained = plain.table().visit_counts();
    plain.run_episode(r, line, EpisodeMode::evaluate);
    CHECK(trained != before);
    CHECK(plain.table().visit_counts() == trained);
  }
}

TEST_CASE("the table starts at the initial value; the visits at 0") {
  qrecover::TrainerParams p;
  p.initial_value = -10.0;
  qrecover::Trainer<> trainer(p);
  CHECK((trainer.table().values().array() == -10.0).all());
  CHECK(trainer.table().total_visits() == 0);
  p.initial_value = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(qrecover::Trainer<>(p), Catch::Contains("TrainerParams.initial_value"));
}
