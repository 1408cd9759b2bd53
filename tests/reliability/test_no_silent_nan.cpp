// No NaN or infinity reaches a table or a table file, whatever the robot or the caller sends:
// each is refused with an error naming it, or (a robot pose) treated as "no pose".
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <optional>

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double infinity = std::numeric_limits<double>::infinity();

template <class Table>
bool all_finite(const Table& table) {
  return table.values().allFinite();
}

/// A robot that reports NaN poses after `good_ticks` ticks.
struct NanPoseRobot {
  int ticks = 0;
  int good_ticks = 3;
  std::optional<qrecover::Pose2D> pose() const {
    if (ticks < good_ticks) {
      return qrecover::Pose2D{0.01 * ticks, 0.0, 0.0};
    }
    return qrecover::Pose2D{not_a_number, 0.0, not_a_number};
  }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() {
    ++ticks;
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) { return true; }
};

/// A table type holding a NaN, as a buggy caller's table could (QTable itself refuses one).
struct TableWithNan {
  std::size_t states() const { return 2; }
  std::size_t actions() const { return 1; }
  double value(std::size_t s, std::size_t) const { return s == 1 ? not_a_number : 0.5; }
  std::uint64_t visits(std::size_t, std::size_t) const { return 1; }
};

}  // namespace

TEST_CASE("QTable::set_value refuses NaN and infinity, naming the entry") {
  qrecover::SeedQTable table;
  table.set_value(2, 3, 0.25);
  CHECK_THROWS_WITH(table.set_value(2, 3, not_a_number), Catch::Contains("Q(2, 3)") &&
                                                             Catch::Contains("nan") &&
                                                             Catch::Contains("must be finite"));
  CHECK_THROWS_AS(table.set_value(2, 3, -infinity), qrecover::InvalidInput);
  CHECK(table.value(2, 3) == 0.25);
}

TEST_CASE("the learner refuses a non-finite reward and an overflowing update, table unchanged") {
  qrecover::SeedQTable table;
  const qrecover::QLearner<qrecover::ConstantRate> learner({0.0}, qrecover::ConstantRate{1.0});
  CHECK_THROWS_WITH(learner.update(table, {1, 2, not_a_number, 3, false}, 0),
                    Catch::Contains("reward") && Catch::Contains("must be finite"));
  CHECK(table.visits(1, 2) == 0);
  table.set_value(1, 2, std::numeric_limits<double>::max());
  const qrecover::QLearner<qrecover::ConstantRate> discounting({1.0}, qrecover::ConstantRate{1.0});
  table.set_value(3, 0, std::numeric_limits<double>::max());
  // reward + gamma * max Q(3, .) overflows to infinity: refused, nothing stored or counted.
  CHECK_THROWS_AS(
      discounting.update(table, {1, 2, std::numeric_limits<double>::max(), 3, false}, 0),
      qrecover::InvalidInput);
  CHECK(table.value(1, 2) == std::numeric_limits<double>::max());
  CHECK(table.visits(1, 2) == 0);
  CHECK(all_finite(table));
}

TEST_CASE("NaN poses from the robot stop the episode without touching the table") {
  qrecover::TrainerParams params;
  params.max_stale_ticks = 2;
  qrecover::Trainer<> trainer(params);
  NanPoseRobot robot;
  const qrecover::StraightLine path;
  const auto record = trainer.run_episode(robot, path, qrecover::EpisodeMode::train);
  CHECK(record.summary.end == qrecover::EpisodeEnd::aborted);
  CHECK(record.summary.abort_reason == qrecover::AbortReason::stale_pose);
  CHECK(record.summary.stale_ticks > 0);
  CHECK(all_finite(trainer.table()));
  CHECK_THROWS_WITH(qrecover::seed_binner().bin(not_a_number), Catch::Contains("must be finite"));
}

TEST_CASE("a table holding a NaN is never written: the old file stays") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "table.qtable";
  qrecover::io::DynamicTable good(2, 1);
  auto meta = qrecover::testing::example_meta(1, 1);
  meta.state_count = 2;
  qrecover::io::save_table(file, meta, good);
  const std::string old_bytes = qrecover::testing::slurp(file);
  CHECK_THROWS_WITH(
      qrecover::io::save_table(file, meta, TableWithNan{}),
      Catch::StartsWith(file.string()) && Catch::Contains("Q(1, 0) = nan is not finite"));
  CHECK(qrecover::testing::slurp(file) == old_bytes);
  CHECK(qrecover::testing::entry_count(dir.path()) == 1);
}
