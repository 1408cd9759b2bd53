// Odometry corrected by late absolute fixes: placed at their stamp, blended in, refused with a
// counted reason. The expected poses are computed here independently of the fusion.
#include <qrecover/robot/pose_fusion.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

using qrecover::FixOutcome;
using qrecover::FusionParams;
using qrecover::Pose2D;
using qrecover::PoseFix;
using qrecover::PoseFusion;

namespace {

constexpr double dt = 0.2;

double distance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double yaw_gap(const Pose2D& a, const Pose2D& b) {
  return std::fabs(qrecover::wrap_angle(a.yaw - b.yaw));
}

FusionParams naive() {
  FusionParams p;
  p.period_s = dt;
  p.blend_time_s = 0.0;
  return p;
}

/// A robot driving at 0.2 m/s while turning 0.1 rad/s, integrated here with small Euler steps;
/// its odometry reports a yaw that drifts 0.05 rad/s off the truth and integrates its position
/// from that yaw (the true speed).
struct DriftingRun {
  std::vector<Pose2D> truth;
  std::vector<Pose2D> odometry;

  explicit DriftingRun(std::size_t ticks) {
    Pose2D t{1.0, -0.5, 0.3};
    Pose2D o = t;
    constexpr int sub = 200;
    for (std::size_t k = 0; k <= ticks; ++k) {
      truth.push_back(t);
      odometry.push_back(o);
      for (int i = 0; i < sub; ++i) {
        const double h = dt / sub;
        t = {t.x + 0.2 * h * std::cos(t.yaw), t.y + 0.2 * h * std::sin(t.yaw), t.yaw + 0.1 * h};
        o = {o.x + 0.2 * h * std::cos(o.yaw), o.y + 0.2 * h * std::sin(o.yaw), o.yaw + 0.15 * h};
      }
    }
  }
};

}  // namespace

TEST_CASE("compose and inverse are the plane's frame changes") {
  const Pose2D a{1.0, 2.0, 0.5};
  const Pose2D b{-0.3, 0.7, 2.9};
  const Pose2D ab = qrecover::compose(a, b);
  // b's position rotated by a's yaw and shifted by a's position, written out.
  CHECK(ab.x == Approx(1.0 + std::cos(0.5) * -0.3 - std::sin(0.5) * 0.7));
  CHECK(ab.y == Approx(2.0 + std::sin(0.5) * -0.3 + std::cos(0.5) * 0.7));
  CHECK(ab.yaw == Approx(qrecover::wrap_angle(3.4)));
  const Pose2D back = qrecover::compose(qrecover::inverse(a), ab);
  CHECK(distance(back, b) < 1e-12);
  CHECK(yaw_gap(back, b) < 1e-12);
}

TEST_CASE("a drifting odometry corrected by exact fixes is the true pose") {
  const DriftingRun run(50);
  REQUIRE(distance(run.truth.back(), run.odometry.back()) > 0.1);  // the drift is real
  PoseFusion<8> fusion(naive());
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const double now = static_cast<double>(k) * dt;
    fusion.record(now, run.odometry[k]);
    REQUIRE(fusion.add_fix({now, run.truth[k]}) == FixOutcome::applied);
    fusion.blend();
    const Pose2D fused = fusion.corrected(run.odometry[k]);
    REQUIRE(distance(fused, run.truth[k]) < 1e-9);
    REQUIRE(yaw_gap(fused, run.truth[k]) < 1e-9);
  }
  CHECK(fusion.counts().applied == run.truth.size());
}

TEST_CASE("a late fix is held against the odometry at its stamp") {
  // The odometry is the truth seen from a wrong start (a constant frame error): the correction
  // is that error's inverse whatever the stamp, so a fix placed at its stamp gives the truth
  // now; placed at the latest odometry (its latency ignored) it would not.
  const DriftingRun run(20);
  const Pose2D error{0.3, -0.2, 0.1};
  std::vector<Pose2D> odometry;
  for (const Pose2D& t : run.truth) {
    odometry.push_back(qrecover::compose(error, t));
  }
  PoseFusion<8> fusion(naive());
  for (std::size_t k = 0; k <= 10; ++k) {
    fusion.record(static_cast<double>(k) * dt, odometry[k]);
  }
  SECTION("three periods late") {
    REQUIRE(fusion.add_fix({7 * dt, run.truth[7]}) == FixOutcome::applied);
    const Pose2D fused = fusion.corrected(odometry[10]);
    CHECK(distance(fused, run.truth[10]) < 1e-9);
    CHECK(yaw_gap(fused, run.truth[10]) < 1e-9);
    // The same fix read as if taken now puts the robot where it was 0.6 s ago.
    PoseFusion<8> ignoring_latency(naive());
    ignoring_latency.record(10 * dt, odometry[10]);
    ignoring_latency.add_fix({10 * dt, run.truth[7]});
    CHECK(distance(ignoring_latency.corrected(odometry[10]), run.truth[10]) > 0.1);
  }
  SECTION("between two odometry poses: the odometry there, interpolated") {
    const Pose2D between{0.5 * (run.truth[6].x + run.truth[7].x),
                         0.5 * (run.truth[6].y + run.truth[7].y),
                         0.5 * (run.truth[6].yaw + run.truth[7].yaw)};
    REQUIRE(fusion.add_fix({6.5 * dt, between}) == FixOutcome::applied);
    // Interpolating the odometry between ticks 6 and 7 matches interpolating the truth up to
    // the curvature of 0.2 m of arc (~1e-4 m): far below the 0.36 m error corrected.
    CHECK(distance(fusion.corrected(odometry[10]), run.truth[10]) < 1e-3);
  }
}

TEST_CASE("a blended correction moves the pose by at most the blend's bound a period") {
  FusionParams p;
  p.period_s = dt;
  p.blend_time_s = 1.0;
  p.max_rate_m_s = 0.1;
  p.max_rate_rad_s = 0.2;
  PoseFusion<8> fusion(p);
  const Pose2D odometry{2.0, 1.0, 0.4};
  fusion.record(0.0, odometry);
  SECTION("a fix far off: capped at max_rate x period, and reached in the end") {
    const Pose2D fix{3.0, 0.0, -0.6};  // 1.41 m and 1 rad away
    REQUIRE(fusion.add_fix({0.0, fix}) == FixOutcome::applied);
    Pose2D before = fusion.corrected(odometry);
    double largest_m = 0.0;
    double largest_rad = 0.0;
    for (int k = 0; k < 200; ++k) {
      fusion.blend();
      const Pose2D after = fusion.corrected(odometry);
      largest_m = std::max(largest_m, distance(after, before));
      largest_rad = std::max(largest_rad, yaw_gap(after, before));
      before = after;
    }
    CHECK(largest_m <= 0.1 * dt + 1e-12);
    CHECK(largest_m > 0.1 * dt - 1e-9);  // the cap, not something smaller, bounded it
    CHECK(largest_rad <= 0.2 * dt + 1e-12);
    CHECK(distance(before, fix) < 1e-6);
    CHECK(yaw_gap(before, fix) < 1e-6);
  }
  SECTION("a fix close by: the blend fraction 1 - exp(-T / tau) of the way each period") {
    const Pose2D fix{2.01, 1.0, 0.4};
    fusion.add_fix({0.0, fix});
    fusion.blend();
    CHECK(fusion.corrected(odometry).x - 2.0 == Approx(0.01 * (1.0 - std::exp(-0.2))));
    fusion.blend();
    CHECK(fusion.corrected(odometry).x - 2.0 ==
          Approx(0.01 * (1.0 - std::exp(-0.2) * std::exp(-0.2))));
  }
  SECTION("without a blend the correction jumps at once (the naive fusion)") {
    PoseFusion<8> jump(naive());
    jump.record(0.0, odometry);
    jump.add_fix({0.0, {3.0, 0.0, -0.6}});
    CHECK(distance(jump.corrected(odometry), {3.0, 0.0, -0.6}) < 1e-12);
  }
}

TEST_CASE("fixes the fusion cannot place are refused, each reason counted") {
  PoseFusion<8> fusion(naive());
  const PoseFix before_any{0.0, {1.0, 0.0, 0.0}};
  CHECK(fusion.add_fix(before_any) == FixOutcome::too_old);  // no odometry yet
  for (std::size_t k = 0; k < 20; ++k) {
    fusion.record(static_cast<double>(k) * dt, {0.1 * static_cast<double>(k), 0.0, 0.0});
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(fusion.add_fix({11 * dt, {5.0, 5.0, 0.0}}) == FixOutcome::too_old);  // kept: 12..19
  CHECK(fusion.add_fix({19 * dt + 0.05, {5.0, 5.0, 0.0}}) == FixOutcome::ahead);
  CHECK(fusion.add_fix({nan, {5.0, 5.0, 0.0}}) == FixOutcome::not_finite);
  CHECK(fusion.add_fix({19 * dt, {nan, 5.0, 0.0}}) == FixOutcome::not_finite);
  CHECK(fusion.add_fix({19 * dt, {5.0, 5.0, inf}}) == FixOutcome::not_finite);
  fusion.blend();
  CHECK(fusion.counts().too_old == 2);
  CHECK(fusion.counts().ahead == 1);
  CHECK(fusion.counts().not_finite == 3);
  CHECK(fusion.counts().applied == 0);
  const Pose2D untouched = fusion.corrected({1.9, 0.0, 0.0});
  CHECK(untouched.x == 1.9);  // no refused fix moved the correction
  CHECK(untouched.y == 0.0);
  CHECK(fusion.add_fix({13 * dt, {1.3, 0.5, 0.0}}) == FixOutcome::applied);  // the oldest kept
  CHECK(fusion.corrected({1.9, 0.0, 0.0}).y == Approx(0.5));
  CHECK(fusion.max_latency_s() == Approx(7 * dt));
}

TEST_CASE("a correction placed by the localizer is blended as a fix's and snapped after a reset") {
  FusionParams p;
  p.period_s = dt;
  p.blend_time_s = 1.0;
  p.max_rate_m_s = std::numeric_limits<double>::infinity();
  PoseFusion<8> fusion(p);
  const Pose2D odometry{2.0, 0.0, 0.0};
  fusion.record(0.0, odometry);
  // map -> odom: the odometry's frame lies 0.1 m to the left of the map's.
  const Pose2D shift{0.0, 0.1, 0.0};
  CHECK(fusion.add_correction(shift) == FixOutcome::applied);
  CHECK(fusion.corrected(odometry).y == 0.0);  // a target, not yet applied
  fusion.blend();
  const double share = -std::expm1(-dt / 1.0);
  CHECK(fusion.corrected(odometry).y == Approx(0.1 * share));
  // As a fix at the same place would do.
  PoseFusion<8> by_fix(p);
  by_fix.record(0.0, odometry);
  REQUIRE(by_fix.add_fix({0.0, qrecover::compose(shift, odometry)}) == FixOutcome::applied);
  by_fix.blend();
  CHECK(by_fix.corrected(odometry).y == Approx(fusion.corrected(odometry).y));
  // After a reset the new correction holds at once.
  const Pose2D after_reset{0.5, -0.2, 0.1};
  CHECK(fusion.add_correction(after_reset) == FixOutcome::applied);
  fusion.snap();
  const Pose2D seen = fusion.corrected(odometry);
  const Pose2D expected = qrecover::compose(after_reset, odometry);
  CHECK(distance(seen, expected) < 1e-12);
  CHECK(yaw_gap(seen, expected) < 1e-12);
  // A correction that is not finite is refused and leaves the target.
  CHECK(fusion.add_correction({std::nan(""), 0.0, 0.0}) == FixOutcome::not_finite);
  fusion.blend();
  CHECK(distance(fusion.corrected(odometry), expected) < 1e-12);
  CHECK(fusion.counts().applied == 2);
  CHECK(fusion.counts().not_finite == 1);
}

TEST_CASE("fusion parameters are refused naming the field and the value") {
  FusionParams p;
  p.blend_time_s = -1.0;
  CHECK_THROWS_WITH(PoseFusion<>(p),
                    Catch::Contains("FusionParams.blend_time_s") && Catch::Contains("-1"));
  p = FusionParams{};
  p.period_s = 0.0;
  CHECK_THROWS_WITH(PoseFusion<>(p), Catch::Contains("FusionParams.period_s"));
  p = FusionParams{};
  p.max_rate_m_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(PoseFusion<>(p), Catch::Contains("FusionParams.max_rate_m_s"));
  p = FusionParams{};
  p.max_rate_rad_s = 0.0;
  CHECK_THROWS_WITH(PoseFusion<>(p), Catch::Contains("FusionParams.max_rate_rad_s"));
}

namespace {

/// A robot whose odometry is off by a constant offset in y, and whose pose can go missing.
struct OffsetRobot {
  Pose2D truth{};
  bool blind = false;
  std::optional<Pose2D> pose() const {
    return blind ? std::nullopt : std::optional<Pose2D>(Pose2D{truth.x, truth.y + 0.3, 0.0});
  }
  void command(const qrecover::VelocityCommand&) {}
  bool wait_for_tick() {
    truth.x += 0.04;
    return true;
  }
  bool begin_episode(const qrecover::EpisodeStart&) {
    truth = {};
    return true;
  }
};

/// The true pose, two periods late, every period.
struct LateTruth {
  const OffsetRobot* robot;
  std::vector<PoseFix> taken;
  std::size_t next = 0;
  std::size_t restarts = 0;
  std::optional<PoseFix> poll(double now) {
    if (taken.empty() || taken.back().stamp_s < now - 1e-9) {
      taken.push_back({now, robot->truth});
    }
    if (next < taken.size() && taken[next].stamp_s <= now - 2 * dt + 1e-9) {
      return taken[next++];
    }
    return std::nullopt;
  }
  void restart() {
    taken.clear();
    next = 0;
    ++restarts;
  }
};

/// A source that never runs dry: the same exact fix at every poll.
struct EndlessFixes {
  std::uint64_t polls = 0;
  std::optional<PoseFix> poll(double now) {
    ++polls;
    return PoseFix{now, Pose2D{}};
  }
  void restart() {}
};

}  // namespace

TEST_CASE("a fix source that never runs dry does not hold the control loop") {
  OffsetRobot robot;
  EndlessFixes fixes;
  using Fused = qrecover::FusedRobot<OffsetRobot, EndlessFixes>;
  Fused fused(robot, fixes, naive());
  REQUIRE(fused.begin_episode({0, qrecover::EpisodeMode::train}));
  CHECK(fixes.polls == Fused::max_fixes_per_tick);
  REQUIRE(fused.wait_for_tick());  // returns: before the bound this tick never did
  CHECK(fixes.polls == 2 * Fused::max_fixes_per_tick);
  CHECK(fused.fusion().counts().applied == 2 * Fused::max_fixes_per_tick);
  CHECK(fused.pose()->y == Approx(0.0).margin(1e-12));  // the fixes still correct it
}

TEST_CASE("FusedRobot hands out the corrected odometry as a RobotIO") {
  static_assert(qrecover::check_robot_io<qrecover::FusedRobot<OffsetRobot, LateTruth>>());
  OffsetRobot robot;
  LateTruth fixes{&robot, {}, 0, 0};
  qrecover::FusedRobot<OffsetRobot, LateTruth> fused(robot, fixes, naive());
  REQUIRE(fused.begin_episode({0, qrecover::EpisodeMode::train}));
  CHECK(fixes.restarts == 1);
  CHECK(fused.pose()->y == Approx(0.3));  // no fix has arrived yet
  fused.wait_for_tick();
  fused.wait_for_tick();
  CHECK(fused.time_s() == Approx(2 * dt));
  CHECK(fused.pose()->y == Approx(0.0).margin(1e-12));  // the fix taken at 0 arrived
  CHECK(fused.pose()->x == Approx(0.08));
  robot.blind = true;
  CHECK_FALSE(fused.pose());
  fused.wait_for_tick();  // no odometry recorded, yet the fix taken at 0.2 s is placed
  CHECK_FALSE(fused.pose());
  CHECK(fused.fusion().counts().applied == 2);
  robot.blind = false;
  REQUIRE(fused.begin_episode({1, qrecover::EpisodeMode::train}));
  CHECK(fixes.restarts == 2);
  CHECK(fused.pose()->y == Approx(0.3));  // started again without a correction
}

namespace {

/// The offset robot with the optional members a route driver uses: it goes on from one lap to
/// the next without a reset, and knows its true pose.
struct LappingRobot : OffsetRobot {
  std::size_t continued = 0;
  void continue_episode(const qrecover::EpisodeStart&) { ++continued; }
  const Pose2D& true_pose() const { return truth; }
};

}  // namespace

TEST_CASE("FusedRobot goes on with its fusion over a robot's next lap and shows its truth") {
  static_assert(!qrecover::detail::is_detected_v<qrecover::detail::continue_episode_t,
                                                 qrecover::FusedRobot<OffsetRobot, LateTruth>>);
  LappingRobot robot;
  LateTruth fixes{&robot, {}, 0, 0};
  qrecover::FusedRobot<LappingRobot, LateTruth> fused(robot, fixes, naive());
  REQUIRE(fused.begin_episode({0, qrecover::EpisodeMode::train}));
  fused.wait_for_tick();
  fused.wait_for_tick();
  REQUIRE(fused.pose()->y == Approx(0.0).margin(1e-12));  // corrected
  fused.continue_episode({1, qrecover::EpisodeMode::train});
  CHECK(robot.continued == 1);
  CHECK(fixes.restarts == 1);                           // the source goes on
  CHECK(fused.pose()->y == Approx(0.0).margin(1e-12));  // and so does the correction
  CHECK(fused.time_s() == Approx(2 * dt));              // and the clock
  CHECK(fused.true_pose().x == robot.truth.x);
}
