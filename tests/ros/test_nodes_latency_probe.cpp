// The latency probe node against the fake Magni over a real rosmaster: what it reports, and
// that it moves only when told the floor is clear. One test case per process (ctest runs each
// alone, inside a private network namespace).
#include "qrecover_ros_test/nodes_world.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <qrecover/geometry/angles.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

using namespace qrecover_ros_test;

namespace {

/// The `latency_s:=X angular_accel_deg_s2:=Y` the latency probe prints for the learner.
struct ProbedBase {
  double latency_s;
  double angular_accel_deg_s2;
};
std::optional<ProbedBase> probed_base(const std::string& log) {
  const std::string key = "configure the learner with latency_s:=";
  const std::string accel_key = " angular_accel_deg_s2:=";
  const std::size_t at = log.find(key);
  const std::size_t accel_at = log.find(accel_key, at);
  if (at == std::string::npos || accel_at == std::string::npos) {
    return std::nullopt;
  }
  return ProbedBase{std::stod(log.substr(at + key.size())),
                    std::stod(log.substr(accel_at + accel_key.size()))};
}

}  // namespace

TEST_CASE(
    "nodes: the latency probe reports the fake Magni's latency_s 0.1 and 0.2 within 25 ms and its "
    "angular acceleration within 20 %",
    "[ros]") {
  World w(/*sim_time=*/false);  // the wall clock, as on the robot
  // The fake Magni's limit under acceleration_limits: 5 rad/s^2, 286 deg/s^2.
  const double magni_accel_deg_s2 = qrecover::rad_to_deg(5.0);
  for (const double latency : {0.1, 0.2}) {
    for (const bool limits : {false, true}) {
      // The 0.2 s robot is also damaged and noisy: the estimate must not depend on the step's
      // size, nor on the bias that acts only while the motors drive.
      std::vector<std::string> fake = {fmt::format("_latency_s:={}", latency),
                                       fmt::format("_acceleration_limits:={}", limits)};
      if (latency == 0.2) {
        fake.insert(fake.end(), {"_bias_deg_s:=-10", "_motor_ratio:=0.9", "_turn_noise_deg_s:=3"});
      }
      w.start_fake(fake);
      const std::string log = fmt::format("probe_{}_{}.log", latency, limits);
      // 1 rad/s: 10 readings on each ramp at 5 rad/s^2, so 3 deg/s of noise moves it little.
      Process probe({"qrecover_latency_probe", "_floor_is_clear:=true", "_steps:=6",
                     "_max_steps:=6", "_turn_rate_rad_s:=1.0", "_settle_s:=0.8", "_hold_s:=1.2"},
                    w.dir.path() / log);
      const std::optional<int> status = probe.wait_exit(60.0);
      INFO(probe.log_text());
      REQUIRE(status);
      CHECK(*status == 0);
      const std::optional<ProbedBase> measured = probed_base(probe.log_text());
      REQUIRE(measured);
      const std::string text = probe.log_text();
      const std::size_t line = text.find("qrecover latency probe:");
      std::fprintf(stderr, "fake Magni latency_s %.3f, acceleration_limits %d: %s\n", latency,
                   limits ? 1 : 0, text.substr(line, text.find('\n', line + 1) - line).c_str());
      std::fprintf(stderr, "  %s\n", text.substr(text.find("configure the learner", line)).c_str());
      CHECK(std::fabs(measured->latency_s - latency) <= 0.025);
      if (limits) {
        CHECK(std::fabs(measured->angular_accel_deg_s2 - magni_accel_deg_s2) <=
              0.2 * magni_accel_deg_s2);
      } else {
        // No limit measured (0: the learner's "no limit known"), or far above the Magni's.
        const bool none = measured->angular_accel_deg_s2 == 0.0;
        CHECK((none || measured->angular_accel_deg_s2 > 3.0 * magni_accel_deg_s2));
        CHECK(has(text, "no limit measured") == none);
      }
      CHECK(has(probe.log_text(), "6 of 6 steps measured"));
      CHECK(last_command_zero(*w.probe));
      for (const Cmd& c : w.probe->cmds()) {
        CHECK(c.linear == 0.0);  // it turns on the spot, never drives
      }
    }
  }
}

TEST_CASE(
    "nodes: at 20 Hz odometry with turn and pose noise the latency probe's defaults find 0.06 and "
    "0.14 s within 15 ms and the angular limit within 15 % in 5 of 5 runs",
    "[ros]") {
  World w(/*sim_time=*/false);
  const double magni_accel_deg_s2 = qrecover::rad_to_deg(5.0);
  // The ten runs at once, each fake Magni and its probe in a namespace of their own: one after
  // the other they would take 10 to 15 minutes.
  struct ProbeRun {
    double latency_s;
    int seed;
    Process fake;
    Process probe;
  };
  std::vector<ProbeRun> runs;
  for (const double latency : {0.06, 0.14}) {
    for (int seed = 1; seed <= 5; ++seed) {
      const std::string ns = fmt::format("__ns:=/probe_{:.0f}ms_{}", 1e3 * latency, seed);
      const std::string name = fmt::format("{:.0f}ms_{}", 1e3 * latency, seed);
      Process fake(
          {"qrecover_fake_magni", ns, "_rate_hz:=20", fmt::format("_latency_s:={}", latency),
           "_acceleration_limits:=true", "_turn_noise_deg_s:=2", "_pose_noise_m:=0.002",
           fmt::format("_seed:={}", seed), "_publish_tf:=false"},
          w.dir.path() / ("fake_" + name + ".log"));
      Process probe({"qrecover_latency_probe", ns, "_floor_is_clear:=true"},
                    w.dir.path() / ("probe_" + name + ".log"));
      runs.push_back({latency, seed, std::move(fake), std::move(probe)});
    }
  }
  for (ProbeRun& run : runs) {
    const std::optional<int> status = run.probe.wait_exit(300.0);
    const std::string text = run.probe.log_text();
    INFO("latency " << run.latency_s << ", seed " << run.seed << ":\n" << text);
    REQUIRE(status);
    CHECK(*status == 0);
    const std::optional<ProbedBase> measured = probed_base(text);
    REQUIRE(measured);
    const std::size_t line = text.find("qrecover latency probe:");
    std::fprintf(stderr, "20 Hz, latency_s %.2f, seed %d: %s\n", run.latency_s, run.seed,
                 text.substr(line, text.find('\n', line + 1) - line).c_str());
    std::fprintf(stderr, "  %s\n", text.substr(text.find("confidence:", line)).c_str());
    CHECK(std::fabs(measured->latency_s - run.latency_s) <= 0.015);
    CHECK(std::fabs(measured->angular_accel_deg_s2 - magni_accel_deg_s2) <=
          0.15 * magni_accel_deg_s2);
  }
}

TEST_CASE("nodes: the latency probe moves only with floor_is_clear and stops on SIGINT", "[ros]") {
  World w(/*sim_time=*/false);
  w.start_fake({});
  {
    Process refused({"qrecover_latency_probe"}, w.dir.path() / "refused.log");
    const std::optional<int> status = refused.wait_exit(20.0);
    REQUIRE(status);
    CHECK(*status == 2);
    CHECK(has(refused.log_text(), "invalid parameter /qrecover_latency_probe/floor_is_clear"));
    CHECK(has(refused.log_text(), "_floor_is_clear:=true"));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(w.probe->cmds().empty());  // not even a zero: it never advertised /cmd_vel

  Process probe({"qrecover_latency_probe", "_floor_is_clear:=true", "_settle_s:=0.3"},
                w.dir.path() / "interrupted.log");
  REQUIRE(wait_until(
      [&] {
        const auto cmds = w.probe->cmds();
        return !cmds.empty() && !cmds.back().zero();
      },
      20.0));
  const Clock::time_point interrupted = Clock::now();
  probe.signal(SIGINT);
  const std::optional<int> status = probe.wait_exit(10.0);
  REQUIRE(status);
  CHECK(*status == 130);
  const ZeroAfter z = zero_after_waiting(*w.probe, interrupted, 0.3);
  REQUIRE(z.first_zero_s);
  std::fprintf(stderr, "first zero %.4f s after SIGINT\n", *z.first_zero_s);
  // The learner's deadline for a stale pose (its 0.25 s timeout, doubled): the probe stops at
  // once (docs/magni_tests.md, "Measured on this machine"), so only a stalled machine comes near
  // it.
  CHECK(*z.first_zero_s < 0.5);
  CHECK(z.moving_after == 0);
  CHECK(w.probe->cmds().back().zero());
}
