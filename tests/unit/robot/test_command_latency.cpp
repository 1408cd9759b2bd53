// Latency split, the command history and the nominal prediction through commands in flight.
#include <qrecover/robot/command_latency.hpp>

#include <catch2/catch.hpp>

using qrecover::CommandHistory;
using qrecover::LatencySplit;
using qrecover::Pose2D;
using qrecover::VelocityCommand;

TEST_CASE("a latency splits into whole periods and a fraction") {
  const LatencySplit none = LatencySplit::of(0.0, 0.2);
  CHECK(none.none());
  const LatencySplit half = LatencySplit::of(0.1, 0.2);
  CHECK(half.periods == 0);
  CHECK(half.fraction_s == Approx(0.1));
  const LatencySplit more = LatencySplit::of(0.25, 0.2);
  CHECK(more.periods == 1);
  CHECK(more.fraction_s == Approx(0.05));
  SECTION("k periods computed as k T are exactly k periods") {
    for (std::size_t k = 1; k <= 1000; ++k) {
      for (const double period : {0.2, 0.1, 0.05, 1.0 / 3.0, 0.02}) {
        const LatencySplit s = LatencySplit::of(static_cast<double>(k) * period, period);
        REQUIRE(s.periods == k);
        REQUIRE(s.fraction_s == 0.0);
      }
    }
  }
}

TEST_CASE("the command history answers newest first and stop before anything was sent") {
  CommandHistory<3> h;
  CHECK(h.ago(0) == qrecover::stop_command);
  CHECK(h.ago(2) == qrecover::stop_command);
  h.push({1.0, 0.0});
  h.push({2.0, 0.0});
  CHECK(h.ago(0).linear == 2.0);
  CHECK(h.ago(1).linear == 1.0);
  CHECK(h.ago(2) == qrecover::stop_command);
  h.push({3.0, 0.0});
  h.push({4.0, 0.0});  // the oldest (1) falls out
  CHECK(h.ago(0).linear == 4.0);
  CHECK(h.ago(1).linear == 3.0);
  CHECK(h.ago(2).linear == 2.0);
  h.clear();
  CHECK(h.ago(0) == qrecover::stop_command);
  CHECK(h.ago(1) == qrecover::stop_command);
}

TEST_CASE("the prediction moves the pose through the commands in flight, oldest first") {
  CommandHistory<4> h;
  const Pose2D start{1.0, 2.0, 0.0};
  SECTION("no latency: the measured pose") {
    h.push({0.2, 0.5});
    const Pose2D p = qrecover::predict_pose(start, h, LatencySplit::of(0.0, 0.2), 0.2);
    CHECK(p.x == start.x);
    CHECK(p.y == start.y);
    CHECK(p.yaw == start.yaw);
  }
  SECTION("straight commands add their distances") {
    h.push({0.1, 0.0});  // two pushes ago: acts for the fraction only
    h.push({0.2, 0.0});
    h.push({0.3, 0.0});
    // 2 periods and 0.05 s: 0.05 s of the oldest in flight, then two whole periods.
    const Pose2D p = qrecover::predict_pose(start, h, LatencySplit::of(0.45, 0.2), 0.2);
    CHECK(p.x == Approx(1.0 + 0.1 * 0.05 + 0.2 * 0.2 + 0.3 * 0.2));
    CHECK(p.y == Approx(2.0));
  }
  SECTION("the order matters: a turn then a drive is not a drive then a turn") {
    h.push({0.0, 1.0});
    h.push({0.5, 0.0});
    const Pose2D turn_first = qrecover::predict_pose(start, h, LatencySplit::of(0.4, 0.2), 0.2);
    CHECK(turn_first.yaw == Approx(0.2));
    CHECK(turn_first.x == Approx(1.0 + 0.1 * std::cos(0.2)));
    CHECK(turn_first.y == Approx(2.0 + 0.1 * std::sin(0.2)));
  }
}
