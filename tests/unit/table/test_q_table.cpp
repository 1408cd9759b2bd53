#include <qrecover/error.hpp>
#include <qrecover/random.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/statistics.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using qrecover::Dynamic;
using qrecover::InvalidInput;
using qrecover::InvalidParameter;
using qrecover::QTable;
using qrecover::Rng;
using qrecover_test::chi_square_critical_999;
using qrecover_test::chi_square_uniform;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

using Fixed = QTable<4, 3>;
using DynamicTable = QTable<>;
using FixedStates = QTable<4, Dynamic>;
using FixedActions = QTable<Dynamic, 3>;
}  // namespace

static_assert(qrecover::SeedQTable::static_states == 10);
static_assert(qrecover::SeedQTable::static_actions == 9);
static_assert(qrecover::SeedQTable::Values::RowsAtCompileTime == 10);
static_assert(qrecover::SeedQTable::Values::ColsAtCompileTime == 9);
static_assert(QTable<>::Values::RowsAtCompileTime == Eigen::Dynamic);
// Fixed-size storage lives inside the object: no heap.
static_assert(sizeof(qrecover::SeedQTable) >= 90 * (sizeof(double) + sizeof(std::uint64_t)));

TEMPLATE_TEST_CASE("Q tables start at zero and store values and visits", "[table]", Fixed,
                   DynamicTable, FixedStates, FixedActions) {
  TestType table(4, 3);
  REQUIRE(table.states() == 4);
  REQUIRE(table.actions() == 3);
  for (std::size_t s = 0; s < 4; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      CHECK(table.value(s, a) == 0.0);
      CHECK(table.visits(s, a) == 0);
    }
  }
  CHECK(table.total_visits() == 0);

  table.set_value(2, 1, -1.25);
  table.set_value(3, 2, 7.5);
  CHECK(table.value(2, 1) == -1.25);
  CHECK(table.value(3, 2) == 7.5);
  CHECK(table.values()(2, 1) == -1.25);
  CHECK(table.value(2, 0) == 0.0);

  CHECK(table.record_visit(1, 2) == 0);
  CHECK(table.record_visit(1, 2) == 1);
  CHECK(table.record_visit(0, 0) == 0);
  CHECK(table.visits(1, 2) == 2);
  CHECK(table.visit_counts()(1, 2) == 2);
  table.set_visits(3, 0, 40);
  CHECK(table.visits(3, 0) == 40);
  CHECK(table.total_visits() == 43);

  table.reset();
  CHECK(table.value(3, 2) == 0.0);
  CHECK(table.visits(3, 0) == 0);
  CHECK(table.total_visits() == 0);
}

TEMPLATE_TEST_CASE("max_value and greedy_action find the best action", "[table]", Fixed,
                   DynamicTable, FixedStates, FixedActions) {
  TestType table(4, 3);
  Rng rng(1);
  // The maximum in each position, so neither the first nor the last action is favoured.
  for (std::size_t best = 0; best < 3; ++best) {
    for (std::size_t a = 0; a < 3; ++a) {
      table.set_value(best, a, a == best ? 2.5 : -1.0 - static_cast<double>(a));
    }
    CHECK(table.max_value(best) == 2.5);
    CHECK(table.greedy_action(best, rng) == best);
  }
  // All negative: the max is the largest negative value, not an initial zero.
  table.set_value(3, 0, -3.0);
  table.set_value(3, 1, -0.5);
  table.set_value(3, 2, -2.0);
  CHECK(table.max_value(3) == -0.5);
  CHECK(table.greedy_action(3, rng) == 1);
  // A unique maximum consumes no random numbers.
  const Rng before = rng;
  for (int i = 0; i < 10; ++i) {
    CHECK(table.greedy_action(3, rng) == 1);
  }
  CHECK(rng == before);
}

TEMPLATE_TEST_CASE("greedy_tried_action ignores actions never updated", "[table]", Fixed,
                   DynamicTable, FixedStates, FixedActions) {
  TestType table(4, 3);
  Rng rng(1);
  // Untried actions keep their initial 0, above every learnt (negative) value.
  table.set_value(0, 1, -2.0);
  table.set_visits(0, 1, 1);
  table.set_value(0, 2, -0.5);
  table.set_visits(0, 2, 3);
  CHECK(table.greedy_action(0, rng) == 0);  // the untried 0 wins the plain greedy choice
  CHECK(table.greedy_tried_action(0, rng) == 2);
  SECTION("a state with nothing tried falls back to the plain greedy choice") {
    table.set_value(1, 2, 1.0);
    CHECK(table.greedy_tried_action(1, rng) == 2);
  }
  SECTION("ties among tried actions are drawn at random, untried ones never") {
    table.set_value(0, 1, -0.5);
    std::size_t picked[3] = {0, 0, 0};
    for (int i = 0; i < 200; ++i) {
      ++picked[table.greedy_tried_action(0, rng)];
    }
    CHECK(picked[0] == 0);
    CHECK(picked[1] > 50);
    CHECK(picked[2] > 50);
  }
}

TEMPLATE_TEST_CASE("least_visited_action finds the fewest visits", "[table]", Fixed, DynamicTable,
                   FixedStates, FixedActions) {
  TestType table(4, 3);
  Rng rng(2);
  table.set_visits(0, 0, 5);
  table.set_visits(0, 1, 2);
  table.set_visits(0, 2, 9);
  CHECK(table.least_visited_action(0, rng) == 1);
  table.set_visits(1, 0, 1);
  table.set_visits(1, 1, 1);
  table.set_visits(1, 2, 0);
  CHECK(table.least_visited_action(1, rng) == 2);
  // Visiting the least visited action tries every action once before repeating any.
  for (int round = 0; round < 4; ++round) {
    std::array<int, 3> seen{};
    for (int i = 0; i < 3; ++i) {
      const std::size_t a = table.least_visited_action(2, rng);
      table.record_visit(2, a);
      ++seen[a];
    }
    CHECK(seen == std::array<int, 3>{1, 1, 1});
  }
}

TEMPLATE_TEST_CASE("Q tables reject out-of-range indices and non-finite values", "[table]", Fixed,
                   DynamicTable, FixedStates, FixedActions) {
  TestType table(4, 3);
  Rng rng(3);
  CHECK_THROWS_AS(table.value(4, 0), InvalidInput);
  CHECK_THROWS_WITH(table.value(4, 0),
                    Catch::Contains("state index = 4") && Catch::Contains("< 4"));
  CHECK_THROWS_WITH(table.value(0, 3),
                    Catch::Contains("action index = 3") && Catch::Contains("< 3"));
  CHECK_THROWS_AS(table.set_value(4, 0, 1.0), InvalidInput);
  CHECK_THROWS_AS(table.set_value(0, 3, 1.0), InvalidInput);
  CHECK_THROWS_AS(table.visits(0, 3), InvalidInput);
  CHECK_THROWS_AS(table.set_visits(4, 0, 1), InvalidInput);
  CHECK_THROWS_AS(table.record_visit(0, 3), InvalidInput);
  CHECK_THROWS_AS(table.record_visit(std::size_t(-1), 0), InvalidInput);
  CHECK_THROWS_WITH(table.max_value(4), Catch::Contains("state index = 4"));
  CHECK_THROWS_WITH(table.greedy_action(4, rng), Catch::Contains("state index = 4"));
  CHECK_THROWS_WITH(table.least_visited_action(4, rng), Catch::Contains("state index = 4"));

  table.set_value(1, 2, 0.75);
  for (const double bad : {kNan, kInf, -kInf}) {
    INFO("value = " << bad);
    CHECK_THROWS_AS(table.set_value(1, 2, bad), InvalidInput);
    CHECK(table.value(1, 2) == 0.75);  // unchanged
  }
  CHECK_THROWS_WITH(table.set_value(1, 2, kNan), Catch::Contains("Q(1, 2) = nan"));
  CHECK(table.total_visits() == 0);  // nothing counted by the failed calls
}

TEST_CASE("Fixed and dynamic tables give the same results for the same operations") {
  QTable<10, 9> fixed;
  QTable<> dynamic(10, 9);
  Rng script(99);
  Rng fixed_rng(5);
  Rng dynamic_rng(5);
  for (int step = 0; step < 5000; ++step) {
    const std::size_t s = qrecover::uniform_index(script, 10);
    const std::size_t a = qrecover::uniform_index(script, 9);
    // Few distinct values, so ties are common.
    const double v = static_cast<double>(qrecover::uniform_index(script, 4));
    fixed.set_value(s, a, v);
    dynamic.set_value(s, a, v);
    CHECK(fixed.record_visit(s, a) == dynamic.record_visit(s, a));
    REQUIRE(fixed.max_value(s) == dynamic.max_value(s));
    REQUIRE(fixed.greedy_action(s, fixed_rng) == dynamic.greedy_action(s, dynamic_rng));
    REQUIRE(fixed.least_visited_action(s, fixed_rng) ==
            dynamic.least_visited_action(s, dynamic_rng));
  }
  CHECK(fixed_rng == dynamic_rng);
  CHECK(fixed.total_visits() == 5000);
  CHECK(fixed.total_visits() == dynamic.total_visits());
  CHECK(fixed.values() == dynamic.values());
  CHECK(fixed.visit_counts() == dynamic.visit_counts());
}

TEST_CASE("greedy_action's tie-break is seeded") {
  qrecover::SeedQTable table;  // all zero: every state is a 9-way tie
  auto draw = [&](std::uint64_t seed) {
    Rng rng(seed);
    std::vector<std::size_t> picks;
    for (int i = 0; i < 200; ++i) {
      picks.push_back(table.greedy_action(static_cast<std::size_t>(i % 10), rng));
    }
    return picks;
  };
  CHECK(draw(17) == draw(17));
  CHECK(draw(17) != draw(18));
  CHECK(draw(0) != draw(1));
  // Any UniformRandomBitGenerator with 64-bit output works.
  std::mt19937_64 mt(3);
  CHECK(table.greedy_action(0, mt) < 9);
}

TEST_CASE("greedy_action's tie-break is uniform over the tied actions") {
  const std::uint64_t draws = 90000;
  SECTION("all 9 actions tied") {
    const qrecover::SeedQTable table;
    Rng rng(2024);
    std::vector<std::uint64_t> counts(9, 0);
    for (std::uint64_t i = 0; i < draws; ++i) {
      ++counts[table.greedy_action(0, rng)];
    }
    const double chi2 = chi_square_uniform(counts);
    INFO("chi-square = " << chi2);
    CHECK(chi2 < chi_square_critical_999(8));
    for (const auto c : counts) {
      // 10000 expected, sd ~ 94.
      CHECK(c > 9500);
      CHECK(c < 10500);
    }
  }
  SECTION("3 of 5 actions tied, with smaller values between them") {
    QTable<> table(1, 5);
    table.set_value(0, 0, 1.0);
    table.set_value(0, 1, 5.0);
    table.set_value(0, 2, 5.0);
    table.set_value(0, 3, 2.0);
    table.set_value(0, 4, 5.0);
    Rng rng(77);
    std::vector<std::uint64_t> counts(5, 0);
    for (std::uint64_t i = 0; i < draws; ++i) {
      ++counts[table.greedy_action(0, rng)];
    }
    CHECK(counts[0] == 0);
    CHECK(counts[3] == 0);
    const std::vector<std::uint64_t> tied{counts[1], counts[2], counts[4]};
    const double chi2 = chi_square_uniform(tied);
    INFO("counts " << counts[1] << " " << counts[2] << " " << counts[4] << ", chi-square " << chi2);
    CHECK(chi2 < chi_square_critical_999(2));
  }
  SECTION("a tie that a larger value breaks later is forgotten") {
    QTable<> table(1, 4);
    table.set_value(0, 0, 3.0);
    table.set_value(0, 1, 3.0);
    table.set_value(0, 2, 7.0);
    table.set_value(0, 3, 7.0);
    Rng rng(8);
    std::vector<std::uint64_t> counts(4, 0);
    for (std::uint64_t i = 0; i < 40000; ++i) {
      ++counts[table.greedy_action(0, rng)];
    }
    CHECK(counts[0] == 0);
    CHECK(counts[1] == 0);
    CHECK(chi_square_uniform({counts[2], counts[3]}) < chi_square_critical_999(1));
  }
}

TEST_CASE("least_visited_action's tie-break is uniform over the least visited actions") {
  QTable<> table(1, 5);
  table.set_visits(0, 0, 3);
  table.set_visits(0, 1, 1);
  table.set_visits(0, 2, 1);
  table.set_visits(0, 3, 1);
  table.set_visits(0, 4, 1);
  Rng rng(31);
  std::vector<std::uint64_t> counts(5, 0);
  for (int i = 0; i < 80000; ++i) {
    ++counts[table.least_visited_action(0, rng)];
  }
  CHECK(counts[0] == 0);
  const double chi2 = chi_square_uniform({counts[1], counts[2], counts[3], counts[4]});
  INFO("chi-square " << chi2);
  CHECK(chi2 < chi_square_critical_999(3));
}

TEST_CASE("Degenerate shapes: one state, one action") {
  Rng rng(4);
  QTable<1, 1> one;
  CHECK(one.greedy_action(0, rng) == 0);
  one.set_value(0, 0, -2.0);
  CHECK(one.max_value(0) == -2.0);
  QTable<3, 1> column;
  column.set_value(2, 0, 4.0);
  CHECK(column.value(2, 0) == 4.0);
  CHECK(column.least_visited_action(2, rng) == 0);
  QTable<1, 3> row;
  row.set_value(0, 2, 4.0);
  CHECK(row.greedy_action(0, rng) == 2);
  QTable<Dynamic, 1> dynamic_column(5, 1);
  dynamic_column.set_value(4, 0, 1.0);
  CHECK(dynamic_column.max_value(4) == 1.0);
}

TEST_CASE("Q table sizes are validated, naming the parameter") {
  CHECK_THROWS_AS(QTable<>(0, 3), InvalidParameter);
  CHECK_THROWS_WITH(QTable<>(0, 3), Catch::Contains("QTable.states = 0"));
  CHECK_THROWS_WITH(QTable<>(3, 0), Catch::Contains("QTable.actions = 0"));
  CHECK_THROWS_WITH(QTable<>(), Catch::Contains("QTable.states = 0"));
  CHECK_THROWS_WITH((QTable<10, 9>(10, 8)),
                    Catch::Contains("QTable.actions = 8") && Catch::Contains("compile-time"));
  CHECK_THROWS_WITH((QTable<10, 9>(11, 9)), Catch::Contains("QTable.states = 11"));
  CHECK_THROWS_WITH((QTable<10, Dynamic>(9, 4)), Catch::Contains("QTable.states = 9"));
  CHECK_NOTHROW(qrecover::SeedQTable());
}
