// The simulated localizer: the true pose at its rate, a latency late, with its noise, from its
// seed; and a flat-tyred SimRobot seen through the fusion of its odometry with those fixes.
#include <qrecover_sim/localization.hpp>
#include <qrecover_sim/scenario.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

using qrecover::Pose2D;
using qrecover::PoseFix;
using qrecover::sim::LocalizationParams;
using qrecover::sim::SimLocalization;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

double distance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }

SimParams flat_tyre() {
  SimParams p;
  p.damage.wheel_radius_scale = 0.97;
  p.seed = 5;
  return p;
}

/// Drives `robot` `ticks` periods at 0.2 m/s, polling `source` after each tick; the true pose
/// of every tick and every fix handed out, with the tick it came at.
struct Drive {
  std::vector<Pose2D> truth;
  std::vector<PoseFix> fixes;
  std::vector<std::size_t> arrived_at;
};
Drive drive(SimRobot& robot, SimLocalization& source, std::size_t ticks) {
  Drive d;
  robot.command({0.2, 0.0});
  for (std::size_t k = 0; k <= ticks; ++k) {
    if (k > 0) {
      robot.wait_for_tick();
    }
    d.truth.push_back(robot.true_pose());
    while (const std::optional<PoseFix> fix = source.poll(robot.time_s())) {
      d.fixes.push_back(*fix);
      d.arrived_at.push_back(k);
    }
  }
  return d;
}

}  // namespace

TEST_CASE("the localizer hands out the true pose at its rate, a latency late") {
  SimRobot robot(flat_tyre());
  LocalizationParams p;
  p.rate_hz = 2.5;  // every second period
  p.noise_m = 0.0;
  p.yaw_noise_rad = 0.0;
  p.latency_s = 0.6;  // three periods
  SimLocalization source(robot, p, 1);
  const Drive d = drive(robot, source, 20);
  REQUIRE(d.fixes.size() == 9);  // taken at ticks 0, 2, ..., 16 and arrived by tick 20
  for (std::size_t i = 0; i < d.fixes.size(); ++i) {
    const std::size_t taken = 2 * i;
    CHECK(d.fixes[i].stamp_s == Approx(0.2 * static_cast<double>(taken)));
    CHECK(d.arrived_at[i] == taken + 3);
    CHECK(distance(d.fixes[i].pose, d.truth[taken]) == 0.0);
    CHECK(d.fixes[i].pose.yaw == d.truth[taken].yaw);
  }
  source.restart();  // what was in flight is dropped; the clock starts again
  CHECK_FALSE(source.poll(0.0));
}

TEST_CASE("the localizer's noise has its standard deviations and follows its seed") {
  SimParams sp = flat_tyre();
  LocalizationParams p;  // 5 Hz, 2 cm, 1 deg, 0.2 s
  p.latency_s = 0.0;
  SimRobot robot(sp);
  SimRobot twin(sp);
  SimLocalization source(robot, p, 9);
  SimLocalization same_seed(twin, p, 9);
  const Drive d = drive(robot, source, 4000);
  const Drive again = drive(twin, same_seed, 4000);
  REQUIRE(d.fixes.size() == 4001);
  double sx = 0.0;
  double sy = 0.0;
  double syaw = 0.0;
  for (std::size_t i = 0; i < d.fixes.size(); ++i) {
    const Pose2D& t = d.truth[d.arrived_at[i]];
    sx += std::pow(d.fixes[i].pose.x - t.x, 2);
    sy += std::pow(d.fixes[i].pose.y - t.y, 2);
    syaw += std::pow(qrecover::wrap_angle(d.fixes[i].pose.yaw - t.yaw), 2);
    REQUIRE(d.fixes[i].pose.x == again.fixes[i].pose.x);
    REQUIRE(d.fixes[i].pose.yaw == again.fixes[i].pose.yaw);
  }
  const double n = static_cast<double>(d.fixes.size());
  // 4001 draws: the sample deviation is within 5 % of the true one (about 4.5 sigma).
  CHECK(std::sqrt(sx / n) == Approx(0.02).epsilon(0.05));
  CHECK(std::sqrt(sy / n) == Approx(0.02).epsilon(0.05));
  CHECK(std::sqrt(syaw / n) == Approx(qrecover::deg_to_rad(1.0)).epsilon(0.05));
  SimRobot other(sp);
  SimLocalization other_seed(other, p, 10);
  CHECK(drive(other, other_seed, 3).fixes[1].pose.x != d.fixes[1].pose.x);
}

TEST_CASE("localizer parameters are refused naming the field and the value") {
  SimRobot robot(flat_tyre());
  LocalizationParams p;
  p.rate_hz = 0.0;
  CHECK_THROWS_WITH(SimLocalization(robot, p, 1),
                    Catch::Contains("LocalizationParams.rate_hz") && Catch::Contains("0"));
  p = LocalizationParams{};
  p.latency_s = -0.1;
  CHECK_THROWS_WITH(SimLocalization(robot, p, 1), Catch::Contains("LocalizationParams.latency_s"));
}

TEST_CASE("a flat tyre seen through exact late fixes: the fused pose follows the truth") {
  SimRobot robot(flat_tyre());
  LocalizationParams p;
  p.noise_m = 0.0;
  p.yaw_noise_rad = 0.0;
  qrecover::FusionParams naive;
  naive.blend_time_s = 0.0;
  qrecover::sim::LocalizedSimRobot localized(robot, p, naive, 1);
  REQUIRE(localized.begin_episode({0, qrecover::EpisodeMode::train}));
  double fused_error = 0.0;
  for (int k = 0; k < 100; ++k) {  // 20 s, 4 m
    localized.command({0.2, 0.0});
    localized.wait_for_tick();
    fused_error = std::max(fused_error, distance(*localized.pose(), robot.true_pose()));
  }
  // The odometry says straight while the robot curves right (docs/simulator.md): 0.7 m after
  // 4 m. The fused pose is late only by what the odometry drifted in the fix's 0.2 s latency.
  CHECK(distance(robot.odometry_pose(), robot.true_pose()) > 0.5);
  CHECK(fused_error < 0.01);
  CHECK(localized.fusion().counts().applied == 100);  // taken at ticks 0-99, one period late
  CHECK(localized.fusion().counts().too_old == 0);
}

TEST_CASE("the scenario's localization is off by default and names its flags") {
  qrecover::sim::Scenario s;
  CHECK_FALSE(s.localized());
  const auto fail = [](const std::string& flag, const std::string& rule) {
    throw std::runtime_error(flag + " " + rule);
  };
  const auto none = [](const auto&) { return false; };
  CHECK_NOTHROW(qrecover::sim::check_localization(s, none, fail));
  s.localization_hz = 5.0;
  s.period_s = 0.001;  // 63 periods kept: 0.063 s, less than 0.2 s
  CHECK_THROWS_WITH(qrecover::sim::check_localization(s, none, fail),
                    Catch::Contains("--localization-latency-s") && Catch::Contains("0.2 s"));
}
