// EpsilonGreedyExplorer keeps epsilon for the last (episode, schedule) it was asked about. These
// tests hold it to the uncached schedule, bit for bit, whatever changes between two calls.
#include <qrecover/explore/explorers.hpp>
#include <qrecover/random.hpp>
#include <qrecover/table/q_table.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

using qrecover::EpsilonGreedyExplorer;
using qrecover::EpsilonSchedule;
using qrecover::Rng;

namespace {

using Table = qrecover::SeedQTable;  // 10 x 9
constexpr std::size_t no_episode = std::numeric_limits<std::size_t>::max();

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// The explorer's epsilon must be the schedule's, bit for bit (so also the sign of a zero).
void require_uncached(const EpsilonGreedyExplorer& e, std::size_t episode) {
  INFO("episode " << episode << ", schedule {" << e.schedule.start << ", " << e.schedule.decay
                  << ", " << e.schedule.min << "}");
  REQUIRE(bits_of(e.epsilon(episode)) == bits_of(e.schedule.epsilon(episode)));
}

/// What choose() does, written without the cache; `explored` says which branch was taken.
std::size_t uncached_choice(const EpsilonGreedyExplorer& e, const Table& t, std::size_t state,
                            std::size_t episode, Rng& rng, bool& explored) {
  explored = qrecover::uniform01(rng) < e.schedule.epsilon(episode);
  if (explored) {
    return qrecover::uniform_index(rng, static_cast<std::uint32_t>(t.actions()));
  }
  return t.greedy_action(state, rng);
}

/// A table with distinct values in every row and some ties, so greedy and random choices differ.
Table varied_table() {
  Table t;
  for (std::size_t s = 0; s < t.states(); ++s) {
    for (std::size_t a = 0; a < t.actions(); ++a) {
      t.set_value(s, a, static_cast<double>((s * 7 + a * 3) % 5));
    }
  }
  return t;
}

}  // namespace

TEST_CASE("epsilon cache: the same value as the schedule when the episode changes") {
  const EpsilonGreedyExplorer e;
  // Forward, repeated, backward, far beyond the floor, and back to the start.
  for (const std::size_t episode :
       {std::size_t{0}, std::size_t{0}, std::size_t{1}, std::size_t{1}, std::size_t{2},
        std::size_t{16}, std::size_t{17}, std::size_t{3}, std::size_t{1000}, std::size_t{0},
        no_episode, std::size_t{5}}) {
    require_uncached(e, episode);
  }
  // The floor is reached between 16 and 17, so the cache served both sides of it.
  CHECK(e.epsilon(16) > e.schedule.min);
  CHECK(e.epsilon(17) == e.schedule.min);
}

TEST_CASE("epsilon cache: an edited schedule is never answered from the cache") {
  EpsilonGreedyExplorer e;
  const std::size_t episode = 4;
  require_uncached(e, episode);
  const double before = e.epsilon(episode);

  SECTION("start") {
    e.schedule.start = 0.6;
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) == Approx(2.0 * before));
  }
  SECTION("decay") {
    e.schedule.decay = 0.5;
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) < before);
  }
  SECTION("min, at an episode where the floor decides") {
    e.schedule.min = 0.25;
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) == 0.25);
    e.schedule.min = 0.02;  // and back: the first value again
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) == before);
  }
  SECTION("a whole new schedule, then the old one again") {
    const EpsilonSchedule old = e.schedule;
    e.schedule = EpsilonSchedule{1.0, 1.0, 0.0};
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) == 1.0);
    e.schedule = old;
    require_uncached(e, episode);
    CHECK(e.epsilon(episode) == before);
  }
  SECTION("episode and schedule both change between two calls") {
    e.schedule.decay = 0.9;
    require_uncached(e, episode + 1);
    e.schedule.start = 0.1;
    require_uncached(e, episode - 1);
  }
}

TEST_CASE("epsilon cache: a zero's sign is not lost (-0.0 == 0.0 but their bits differ)") {
  // validate() accepts a floor of -0.0 (-0.0 >= 0); std::max(min, x) then returns min when
  // x is +0.0, so the two schedules below give zeros of opposite signs.
  EpsilonGreedyExplorer e(EpsilonSchedule{0.0, 0.5, -0.0});
  e.validate();
  require_uncached(e, 3);
  CHECK(std::signbit(e.epsilon(3)));
  e.schedule.min = 0.0;
  require_uncached(e, 3);
  CHECK_FALSE(std::signbit(e.epsilon(3)));
}

TEST_CASE("epsilon cache: right from the first call, even for the cache's own start key") {
  // The cache starts out holding the key {no_episode, -1, -1, -1} with its true epsilon, so
  // asking exactly that is answered correctly too.
  const EpsilonGreedyExplorer odd(EpsilonSchedule{-1.0, -1.0, -1.0});
  require_uncached(odd, no_episode);
  const EpsilonGreedyExplorer fresh;
  require_uncached(fresh, no_episode);
  const EpsilonGreedyExplorer other;
  require_uncached(other, 7);
}

TEST_CASE("epsilon cache: a copy keeps answering for its own schedule") {
  EpsilonGreedyExplorer a;
  require_uncached(a, 2);  // a's cache now holds episode 2
  EpsilonGreedyExplorer b = a;
  b.schedule.start = 0.9;
  require_uncached(b, 2);
  require_uncached(a, 2);
  CHECK(a.epsilon(2) != b.epsilon(2));
}

TEST_CASE("epsilon cache: choose() makes the choices and draws of the uncached schedule") {
  const Table t = varied_table();
  EpsilonGreedyExplorer e;
  Rng cached(2024);
  Rng plain(2024);
  std::size_t explored_count = 0;
  std::size_t choices = 0;
  // Episodes change every 50 choices (also backwards) and the schedule is edited in between.
  const std::size_t episodes[] = {0, 1, 2, 2, 0, 9, 30, 5};
  std::size_t round = 0;
  for (const std::size_t episode : episodes) {
    if (round == 3) {
      e.schedule.start = 0.8;
    } else if (round == 5) {
      e.schedule.decay = 0.99;
    } else if (round == 6) {
      e.schedule.min = 0.4;
    }
    ++round;
    for (std::size_t i = 0; i < 50; ++i) {
      const std::size_t state = (i * 3 + round) % t.states();
      bool explored = false;
      const std::size_t expected = uncached_choice(e, t, state, episode, plain, explored);
      REQUIRE(e.choose(t, state, episode, cached) == expected);
      REQUIRE(cached == plain);
      explored_count += explored ? 1U : 0U;
      ++choices;
    }
  }
  CHECK(choices == 400);
  // Both branches were taken, so the comparison against epsilon decided something.
  CHECK(explored_count > 0);
  CHECK(explored_count < choices);
}
