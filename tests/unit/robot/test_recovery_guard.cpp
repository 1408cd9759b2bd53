#include <qrecover/action/action_set.hpp>
#include <qrecover/robot/recovery_guard.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <optional>
#include <vector>

using qrecover::RecoveryGuard;
using qrecover::RecoveryGuardParams;

namespace {

const qrecover::SeedActionSet actions = qrecover::seed_actions();
constexpr std::size_t bins = 10;
constexpr std::size_t clockwise = 0;          // -50 deg/s
constexpr std::size_t counter_clockwise = 8;  // +50 deg/s

/// What the guard answers for each bin of a sequence of decisions.
std::vector<std::optional<std::size_t>> run(RecoveryGuard& guard,
                                            const std::vector<std::size_t>& bin_sequence,
                                            std::size_t bin_count = bins) {
  std::vector<std::optional<std::size_t>> out;
  for (const std::size_t b : bin_sequence) {
    out.push_back(guard.check(b, bin_count, actions));
  }
  return out;
}

const std::optional<std::size_t> none = std::nullopt;

}  // namespace

TEST_CASE("the seed's action set has its strongest turns at the ends") {
  REQUIRE(actions.most_clockwise() == clockwise);
  REQUIRE(actions.most_counter_clockwise() == counter_clockwise);
}

TEST_CASE("the guard acts on exactly the 4th consecutive step in bin 0, turning clockwise") {
  RecoveryGuard guard;
  using V = std::vector<std::optional<std::size_t>>;
  CHECK(run(guard, {0, 0, 0}) == V{none, none, none});
  CHECK(guard.consecutive_extreme_steps() == 3);
  CHECK(guard.check(0, bins, actions) == clockwise);
  CHECK(guard.consecutive_extreme_steps() == 4);
  // and keeps acting while the robot stays there
  CHECK(run(guard, {0, 0}) == V{clockwise, clockwise});
}

TEST_CASE(
    "the guard acts on exactly the 4th consecutive step in bin 9, turning counter-clockwise") {
  RecoveryGuard guard;
  using V = std::vector<std::optional<std::size_t>>;
  CHECK(run(guard, {9, 9, 9, 9, 9}) == V{none, none, none, counter_clockwise, counter_clockwise});
}

TEST_CASE("the count resets when the robot leaves the extreme bin") {
  RecoveryGuard guard;
  using V = std::vector<std::optional<std::size_t>>;
  CHECK(run(guard, {0, 0, 0, 1, 0, 0, 0}) == V{none, none, none, none, none, none, none});
  CHECK(guard.consecutive_extreme_steps() == 3);
  CHECK(guard.check(0, bins, actions) == clockwise);
  // after acting, one step in the middle resets it again
  CHECK(run(guard, {5, 0, 0, 0, 0}) == V{none, none, none, none, clockwise});
}

TEST_CASE("switching from one extreme to the other restarts the count") {
  RecoveryGuard guard;
  using V = std::vector<std::optional<std::size_t>>;
  CHECK(run(guard, {0, 0, 0, 9, 9, 9, 9}) ==
        V{none, none, none, none, none, none, counter_clockwise});
  CHECK(run(guard, {0, 0, 0, 0}) == V{none, none, none, clockwise});
}

TEST_CASE("reset() forgets the count") {
  RecoveryGuard guard;
  run(guard, {9, 9, 9});
  guard.reset();
  CHECK(guard.consecutive_extreme_steps() == 0);
  using V = std::vector<std::optional<std::size_t>>;
  CHECK(run(guard, {9, 9, 9, 9}) == V{none, none, none, counter_clockwise});
}

TEST_CASE("a disabled guard never acts") {
  RecoveryGuardParams p;
  p.enabled = false;
  RecoveryGuard guard(p);
  for (int i = 0; i < 50; ++i) {
    REQUIRE_FALSE(guard.check(0, bins, actions).has_value());
  }
  for (int i = 0; i < 50; ++i) {
    REQUIRE_FALSE(guard.check(9, bins, actions).has_value());
  }
}

TEST_CASE("max_extreme_steps sets how long the guard waits") {
  using V = std::vector<std::optional<std::size_t>>;
  RecoveryGuardParams p;
  p.max_extreme_steps = 1;
  RecoveryGuard after_one(p);
  CHECK(run(after_one, {0, 0, 4, 9, 9}) == V{none, clockwise, none, none, counter_clockwise});
  p.max_extreme_steps = 0;
  RecoveryGuard at_once(p);
  CHECK(run(at_once, {0, 3, 9}) == V{clockwise, none, counter_clockwise});
}

TEST_CASE("the extremes follow the bin count") {
  using V = std::vector<std::optional<std::size_t>>;
  RecoveryGuard guard;
  // with 5 bins, 4 is the last bin and 9 cannot occur
  CHECK(run(guard, {4, 4, 4, 4}, 5) == V{none, none, none, counter_clockwise});
  CHECK(run(guard, {3, 3, 3, 3}, 5) == V{none, none, none, none});
}

TEST_CASE("the guard uses the action set's own strongest turns") {
  // Unordered actions: the most clockwise is index 1, the most counter-clockwise index 0.
  const qrecover::ActionSet<3> unordered{{0.2, 1.0}, {0.2, -1.0}, {0.2, 0.0}};
  RecoveryGuard guard;
  for (int i = 0; i < 3; ++i) {
    REQUIRE_FALSE(guard.check(0, bins, unordered).has_value());
  }
  CHECK(guard.check(0, bins, unordered) == std::size_t{1});
  guard.reset();
  for (int i = 0; i < 3; ++i) {
    REQUIRE_FALSE(guard.check(9, bins, unordered).has_value());
  }
  CHECK(guard.check(9, bins, unordered) == std::size_t{0});
}
