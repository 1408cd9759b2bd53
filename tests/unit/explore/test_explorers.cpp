#include <qrecover/concepts.hpp>
#include <qrecover/explore/explorers.hpp>
#include <qrecover/random.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::EpsilonGreedyExplorer;
using qrecover::EpsilonSchedule;
using qrecover::GreedyExplorer;
using qrecover::LeastVisitedExplorer;
using qrecover::Rng;
using qrecover::UniformRandomExplorer;

namespace {

using Table = qrecover::SeedQTable;  // 10 x 9
constexpr std::size_t actions = 9;

/// A table whose state 2 has the unique best action 6 and no two equal values.
Table table_with_best_action() {
  Table t;
  for (std::size_t a = 0; a < actions; ++a) {
    t.set_value(2, a, -1.0 - 0.1 * static_cast<double>(a));
  }
  t.set_value(2, 6, 0.5);
  return t;
}

/// n choices in `state` during episode `episode`, begun on a copy of `explorer`.
template <class Explorer>
std::vector<std::size_t> choices(Explorer explorer, const Table& t, std::size_t state,
                                 std::size_t episode, std::uint64_t seed, std::size_t n) {
  explorer.begin_episode(episode);
  Rng rng(seed);
  std::vector<std::size_t> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(explorer.choose(t, state, rng));
  }
  return out;
}

std::array<std::size_t, actions> histogram(const std::vector<std::size_t>& picks) {
  std::array<std::size_t, actions> counts{};
  for (const std::size_t a : picks) {
    REQUIRE(a < actions);
    ++counts[a];
  }
  return counts;
}

EpsilonGreedyExplorer constant_epsilon(double epsilon) {
  EpsilonGreedyExplorer e;
  e.schedule.start = epsilon;
  e.schedule.decay = 1.0;
  e.schedule.min = 0.0;
  e.begin_episode(0);
  return e;
}

}  // namespace

#if QRECOVER_HAS_CONCEPTS
namespace {
/// The explorer API of before begin_episode(): choose() took the episode.
struct EpisodeArgumentExplorer {
  void validate() const {}
  template <class T, class G>
  std::size_t choose(const T&, std::size_t, std::size_t, G&) const {
    return 0;
  }
};
/// A complete explorer but for begin_episode().
struct NoBeginEpisodeExplorer {
  void validate() const {}
  template <class T, class G>
  std::size_t choose(const T&, std::size_t, G&) const {
    return 0;
  }
};
}  // namespace
using DynamicTable = qrecover::QTable<>;
static_assert(qrecover::Explorer<UniformRandomExplorer, Table, Rng>);
static_assert(qrecover::Explorer<LeastVisitedExplorer, Table, Rng>);
static_assert(qrecover::Explorer<GreedyExplorer, Table, Rng>);
static_assert(qrecover::Explorer<EpsilonGreedyExplorer, Table, Rng>);
static_assert(qrecover::Explorer<EpsilonGreedyExplorer, DynamicTable, std::mt19937_64>);
static_assert(!qrecover::Explorer<int, Table, Rng>);
static_assert(!qrecover::Explorer<EpisodeArgumentExplorer, Table, Rng>);
static_assert(!qrecover::Explorer<NoBeginEpisodeExplorer, Table, Rng>);
static_assert(!qrecover::Explorer<GreedyExplorer, int, Rng>);             // not a table
static_assert(!qrecover::Explorer<GreedyExplorer, Table, std::mt19937>);  // 32-bit draws
static_assert(qrecover::ValueTable<Table> && qrecover::ValueTable<DynamicTable>);
static_assert(qrecover::RandomGenerator<Rng> && !qrecover::RandomGenerator<int>);
#endif

TEST_CASE("least-visited tries every action once before repeating any (many seeds)") {
  const LeastVisitedExplorer explorer;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    Table t;
    Rng rng(seed);
    // Three rounds: in round r every action is taken exactly once, in some order.
    for (int round = 0; round < 3; ++round) {
      std::array<int, actions> seen{};
      for (std::size_t i = 0; i < actions; ++i) {
        const std::size_t a = explorer.choose(t, 4, rng);
        REQUIRE(a < actions);
        INFO("seed " << seed << " round " << round << " pick " << i << " action " << a);
        REQUIRE(seen[a] == 0);
        seen[a] = 1;
        t.record_visit(4, a);
      }
    }
    for (std::size_t a = 0; a < actions; ++a) {
      REQUIRE(t.visits(4, a) == 3);
    }
  }
}

TEST_CASE("least-visited picks the unique least-visited action whatever the values") {
  Table t;
  for (std::size_t a = 0; a < actions; ++a) {
    t.set_visits(1, a, 5);
    t.set_value(1, a, static_cast<double>(a));
  }
  t.set_visits(1, 3, 2);
  for (const std::size_t a : choices(LeastVisitedExplorer{}, t, 1, 0, 9, 200)) {
    REQUIRE(a == 3);
  }
}

TEST_CASE("least-visited breaks ties roughly uniformly, and only among the tied") {
  Table t;
  for (std::size_t a = 0; a < actions; ++a) {
    t.set_visits(0, a, 1);
  }
  t.set_visits(0, 1, 0);
  t.set_visits(0, 5, 0);
  t.set_visits(0, 8, 0);
  const auto counts = histogram(choices(LeastVisitedExplorer{}, t, 0, 0, 77, 30000));
  for (std::size_t a = 0; a < actions; ++a) {
    INFO("action " << a << " picked " << counts[a]);
    if (a == 1 || a == 5 || a == 8) {
      CHECK(counts[a] > 9000);  // 10000 expected; sd ~ 82
      CHECK(counts[a] < 11000);
    } else {
      CHECK(counts[a] == 0);
    }
  }
}

TEST_CASE("uniform random is roughly uniform and ignores the table") {
  const Table t = table_with_best_action();
  const auto counts = histogram(choices(UniformRandomExplorer{}, t, 2, 0, 5, 90000));
  for (std::size_t a = 0; a < actions; ++a) {
    INFO("action " << a << " picked " << counts[a]);
    CHECK(counts[a] > 9500);  // 10000 expected; sd ~ 94
    CHECK(counts[a] < 10500);
  }
}

TEST_CASE("greedy picks the best action") {
  const Table t = table_with_best_action();
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    for (const std::size_t a : choices(GreedyExplorer{}, t, 2, 0, seed, 20)) {
      REQUIRE(a == 6);
    }
  }
}

TEST_CASE("greedy breaks exact ties at random between the best actions only") {
  Table t;
  for (std::size_t a = 0; a < actions; ++a) {
    t.set_value(7, a, -1.0);
  }
  t.set_value(7, 0, 2.0);
  t.set_value(7, 4, 2.0);
  const auto counts = histogram(choices(GreedyExplorer{}, t, 7, 0, 11, 20000));
  CHECK(counts[0] + counts[4] == 20000);
  CHECK(counts[0] > 9000);  // 10000 expected; sd ~ 71
  CHECK(counts[4] > 9000);
}

TEST_CASE("EpsilonSchedule: max(min, start * decay^episode), never increasing") {
  const EpsilonSchedule s;  // 0.3, 0.85, 0.02
  REQUIRE_NOTHROW(s.validate());
  CHECK(s.epsilon(0) == 0.3);
  CHECK(s.epsilon(1) == Approx(0.255));
  CHECK(s.epsilon(2) == Approx(0.21675));
  CHECK(s.epsilon(16) == Approx(0.3 * std::pow(0.85, 16)));  // 0.0222
  CHECK(s.epsilon(17) == 0.02);                              // 0.3 * 0.85^17 = 0.0189
  CHECK(s.epsilon(1000) == 0.02);
  for (std::size_t e = 0; e < 200; ++e) {
    REQUIRE(s.epsilon(e + 1) <= s.epsilon(e));
    REQUIRE(s.epsilon(e) >= 0.0);
    REQUIRE(s.epsilon(e) <= 1.0);
  }
}

TEST_CASE("EpsilonSchedule rejects values outside [0, 1] and names them") {
  const double nan_value = std::numeric_limits<double>::quiet_NaN();
  const auto message = [](EpsilonSchedule s) {
    return qrecover_test::message_of<qrecover::InvalidParameter>([&] { s.validate(); });
  };
  CHECK_THAT(message({1.5, 0.85, 0.02}), Contains("EpsilonSchedule.start = 1.5"));
  CHECK_THAT(message({-0.1, 0.85, 0.0}), Contains("EpsilonSchedule.start = -0.1"));
  CHECK_THAT(message({nan_value, 0.85, 0.02}), Contains("EpsilonSchedule.start = nan"));
  CHECK_THAT(message({0.3, 0.0, 0.02}), Contains("EpsilonSchedule.decay = 0"));
  CHECK_THAT(message({0.3, 1.5, 0.02}), Contains("EpsilonSchedule.decay = 1.5"));
  CHECK_THAT(message({0.3, 0.85, -0.1}), Contains("EpsilonSchedule.min = -0.1"));
  CHECK_THAT(message({0.3, 0.85, 0.5}), Contains("EpsilonSchedule.min = 0.5"));
  CHECK_THAT(qrecover_test::message_of<qrecover::InvalidParameter>(
                 [] { constant_epsilon(2.0).validate(); }),
             Contains("EpsilonSchedule.start = 2"));
  CHECK_NOTHROW(EpsilonSchedule{0.0, 1.0, 0.0}.validate());
  CHECK_NOTHROW(EpsilonSchedule{1.0, 1.0, 1.0}.validate());
}

TEST_CASE("epsilon-greedy splits greedy and random choices by epsilon") {
  const Table t = table_with_best_action();  // best action 6 in state 2
  const std::size_t n = 40000;
  const auto greedy_share = [&](const EpsilonGreedyExplorer& e, std::size_t episode) {
    const auto counts = histogram(choices(e, t, 2, episode, 123, n));
    return static_cast<double>(counts[6]) / static_cast<double>(n);
  };
  // P(best) = (1 - eps) + eps / 9; sd of the share < 0.0025
  CHECK(greedy_share(constant_epsilon(0.0), 0) == 1.0);
  CHECK(greedy_share(constant_epsilon(0.5), 0) == Approx(0.5 + 0.5 / 9).margin(0.015));
  CHECK(greedy_share(constant_epsilon(1.0), 0) == Approx(1.0 / 9).margin(0.015));

  // With the schedule 0.8 * 0.5^episode: episode 0 -> 0.8, 3 -> 0.1, 10 -> min 0.05.
  EpsilonGreedyExplorer decaying;
  decaying.schedule = {0.8, 0.5, 0.05};
  REQUIRE_NOTHROW(decaying.validate());
  CHECK(greedy_share(decaying, 0) == Approx(0.2 + 0.8 / 9).margin(0.015));
  CHECK(greedy_share(decaying, 3) == Approx(0.9 + 0.1 / 9).margin(0.015));
  CHECK(greedy_share(decaying, 10) == Approx(0.95 + 0.05 / 9).margin(0.015));

  // The random choices are uniform over all actions.
  const auto counts = histogram(choices(constant_epsilon(1.0), t, 2, 0, 321, 45000));
  for (std::size_t a = 0; a < actions; ++a) {
    INFO("action " << a << " picked " << counts[a]);
    CHECK(counts[a] > 4600);  // 5000 expected; sd ~ 67
    CHECK(counts[a] < 5400);
  }
}

TEST_CASE("every explorer is deterministic for a seed") {
  Table t = table_with_best_action();
  // give state 0 ties in both values and visits
  t.set_visits(0, 2, 1);
  const auto same_for_seed = [&](const auto& explorer, bool random) {
    for (const std::size_t state : {std::size_t{0}, std::size_t{2}}) {
      const auto a = choices(explorer, t, state, 1, 99, 500);
      const auto b = choices(explorer, t, state, 1, 99, 500);
      CHECK(a == b);
      if (random) {
        CHECK(a != choices(explorer, t, state, 1, 100, 500));
      }
    }
  };
  same_for_seed(UniformRandomExplorer{}, true);
  same_for_seed(LeastVisitedExplorer{}, true);
  same_for_seed(constant_epsilon(0.5), true);
  same_for_seed(GreedyExplorer{}, false);
  // greedy with ties in state 0 (all zero values) still depends on the seed
  CHECK(choices(GreedyExplorer{}, t, 0, 0, 1, 200) != choices(GreedyExplorer{}, t, 0, 0, 2, 200));
}

TEST_CASE("explorers draw only from the caller's generator") {
  // The same generator state after the same choices: nothing hidden is consumed or kept.
  const Table t = table_with_best_action();
  Rng a(8);
  Rng b(8);
  const EpsilonGreedyExplorer e = constant_epsilon(0.3);
  for (int i = 0; i < 100; ++i) {
    REQUIRE(e.choose(t, 2, a) == e.choose(t, 2, b));
  }
  CHECK(a == b);
  // greedy draws nothing when a state's values are all distinct
  Rng c(8);
  const Rng before = c;
  GreedyExplorer{}.choose(t, 2, c);
  CHECK(c == before);
}

TEST_CASE("epsilon-greedy evaluates its schedule in begin_episode, for that episode") {
  EpsilonGreedyExplorer e(EpsilonSchedule{0.8, 0.5, 0.05});
  CHECK(e.epsilon() == 0.8);  // episode 0 before any begin_episode
  for (const std::size_t episode : {3U, 3U, 0U, 1U, 10U, 2U}) {
    e.begin_episode(episode);
    REQUIRE(e.epsilon() == e.schedule.epsilon(episode));
  }
  // An edited schedule counts from the next episode on.
  e.begin_episode(1);
  e.schedule.start = 0.2;
  CHECK(e.epsilon() == 0.4);
  e.begin_episode(1);
  CHECK(e.epsilon() == 0.1);
}

TEST_CASE("epsilon-greedy explores exactly when a draw falls below the episode's epsilon") {
  Table t = table_with_best_action();  // best action 6 in state 2
  EpsilonGreedyExplorer e;             // 0.3 * 0.85^episode, at least 0.02
  Rng rng(2024);
  Rng replay(2024);
  std::size_t explored = 0;
  std::size_t choices_made = 0;
  for (const std::size_t episode : {0U, 1U, 5U, 2U, 30U}) {
    e.begin_episode(episode);
    const double epsilon = e.schedule.epsilon(episode);
    for (int i = 0; i < 200; ++i) {
      const std::size_t chosen = e.choose(t, 2, rng);
      std::size_t expected = 6;
      if (qrecover::uniform01(replay) < epsilon) {
        expected = qrecover::uniform_index(replay, static_cast<std::uint32_t>(actions));
        ++explored;
      }
      REQUIRE(chosen == expected);
      REQUIRE(rng == replay);
      ++choices_made;
    }
  }
  // Both branches were taken, so the comparison with epsilon decided something.
  CHECK(explored > 0);
  CHECK(explored < choices_made);
}

TEST_CASE("begin_episode changes nothing for the explorers without a schedule") {
  Table t = table_with_best_action();
  t.set_visits(0, 2, 1);
  const auto same_after_begin = [&](auto explorer) {
    const auto before = choices(explorer, t, 0, 0, 5, 300);
    CHECK(before == choices(explorer, t, 0, 1000, 5, 300));
  };
  same_after_begin(UniformRandomExplorer{});
  same_after_begin(LeastVisitedExplorer{});
  same_after_begin(GreedyExplorer{});
}

TEST_CASE("count-bonus adds bonus / sqrt(1 + updates) to each value") {
  Table table;
  Rng rng(3);
  const qrecover::CountBonusExplorer explorer{1.0};
  for (std::size_t a = 0; a < actions; ++a) {
    table.set_value(0, a, -1.0);
    table.set_visits(0, a, 3);  // bonus 0.5 each: -0.5
  }
  table.set_value(0, 4, -0.2);
  table.set_visits(0, 4, 99);  // -0.2 + 0.1 = -0.1: the best
  CHECK(explorer.choose(table, 0, rng) == 4);
  table.set_value(0, 7, -1.05);
  table.set_visits(0, 7, 0);  // -1.05 + 1 = -0.05: untried beats it
  CHECK(explorer.choose(table, 0, rng) == 7);
  SECTION("no bonus is greedy") {
    const qrecover::CountBonusExplorer greedy{0.0};
    CHECK(greedy.choose(table, 0, rng) == 4);
  }
  SECTION("a bad bonus is named") {
    CHECK_THROWS_WITH(qrecover::CountBonusExplorer{-1.0}.validate(),
                      Contains("CountBonusExplorer.bonus = -1"));
  }
}

TEST_CASE("directed exploration heads for the least-learnt successor states") {
  Table table;
  Rng rng(5);
  qrecover::DirectedExplorer explorer{1.0};
  explorer.reserve(table.states(), table.actions());
  for (std::size_t a = 0; a < actions; ++a) {
    table.set_value(0, a, -1.0);
  }
  // Action 2 has led to state 5, learnt 99 times; action 6 to state 7, never learnt.
  table.set_visits(5, 0, 99);
  for (int i = 0; i < 4; ++i) {
    explorer.observe(0, 2, 5);
    explorer.observe(0, 6, 7);
  }
  for (std::size_t a = 0; a < actions; ++a) {
    if (a != 2 && a != 6) {
      table.set_value(0, a, -5.0);  // far worse: only 2 and 6 compete
    }
  }
  CHECK(explorer.choose(table, 0, rng) == 6);  // -1 + 1 beats -1 + 0.1
  table.set_value(0, 6, -1.95);                // -0.95 against -0.9: now the known one wins
  CHECK(explorer.choose(table, 0, rng) == 2);
  SECTION("an untried action counts as leading to a state never learnt") {
    table.set_value(0, 4, -1.5);  // never observed: -1.5 + 1 = -0.5, the best
    CHECK(explorer.choose(table, 0, rng) == 4);
  }
  SECTION("re-opening scales the transition counts as the table's visits are") {
    explorer.observe(0, 2, 4);  // 4 to state 5 and 1 to state 4: halved, 2 and 0
    explorer.reopen(0.5);
    CHECK(explorer.tried(0, 2) == 2);
    CHECK(explorer.tried(0, 6) == 2);
    explorer.reopen(0.0);
    CHECK(explorer.tried(0, 2) == 0);
    table.set_value(0, 6, -1.95);  // both untried again: the higher value wins
    CHECK(explorer.choose(table, 0, rng) == 2);
  }
  SECTION("a table of another size is refused, naming both") {
    qrecover::QTable<qrecover::Dynamic, qrecover::Dynamic> other(3, 2);
    CHECK_THROWS_WITH(explorer.choose(other, 0, rng), Contains("3 x 2") && Contains("10 x 9"));
  }
}
