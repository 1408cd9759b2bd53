// The latency probe's timing and statistics (no ROS): closed loop against a synthetic 50 Hz
// odometry of a robot that acts on its commands a known time late and ramps under a known
// angular acceleration.
#include "qrecover_magni/latency_probe.hpp"

#include <catch2/catch.hpp>

#include <qrecover/geometry/angles.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <string>
#include <vector>

using qrecover::deg_to_rad;
using namespace qrecover::magni;

namespace {

/// A robot turning on the spot, as the fake Magni does: the command sent `latency_s` earlier,
/// ramped at `accel_rad_s2` (infinite: at once), times `gain`, plus `bias` and Gaussian noise per
/// odometry interval while the ramped command is not zero (a stopped drive stays still). Yaw is
/// integrated in 0.1 ms pieces.
struct Plant {
  double latency_s = 0.0;
  double accel_rad_s2 = std::numeric_limits<double>::infinity();
  double gain = 1.0;
  double bias_rad_s = 0.0;
  double noise_rad_s = 0.0;
  double rest_rate_rad_s = 0.0;  ///< turns even when still (not standstill)
  double period_s = 0.02;
  unsigned seed = 1;
  /// Every 50th interval an extra reading 0.1 ms after the regular one (a loaded robot's odometry).
  bool close_pairs = false;
};

struct Sent {
  double t;
  double rate;
};

struct Run {
  LatencyProbe probe;
  std::vector<Sent> sent;  ///< every command change, in time order
};

Run run(const Plant& plant, const LatencyProbeParams& params) {
  Run r{LatencyProbe(params), {}};
  std::mt19937 rng(plant.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double t = 1000.0;  // stamps are absolute times, never 0
  double yaw = 0.0;
  std::size_t acting = 0;  // index into sent of the command acting now (0: none yet)
  double ramped = 0.0;     // the acting command after the acceleration ramp
  for (std::size_t k = 0; k < 200000 && !r.probe.done(); ++k) {
    const double cmd = r.probe.on_odometry(t, yaw);
    if (r.sent.empty() || r.sent.back().rate != cmd) {
      r.sent.push_back({t, cmd});
    }
    const double noise = plant.noise_rad_s * normal(rng);
    constexpr int pieces = 200;
    const double h = plant.period_s / pieces;
    for (int i = 0; i < pieces; ++i) {
      const double tau = t + (i + 0.5) * h;
      while (acting < r.sent.size() && r.sent[acting].t + plant.latency_s <= tau) {
        ++acting;
      }
      const double c = acting == 0 ? 0.0 : r.sent[acting - 1].rate;
      const double reach = plant.accel_rad_s2 * h;
      ramped = c > ramped ? std::min(c, ramped + reach) : std::max(c, ramped - reach);
      const double rate = plant.rest_rate_rad_s +
                          (ramped == 0.0 ? 0.0 : plant.gain * ramped + plant.bias_rad_s + noise);
      yaw = qrecover::wrap_angle(yaw + rate * h);
      if (plant.close_pairs && k % 50 == 25 && i == 0) {
        const double extra = r.probe.on_odometry(t + h, yaw);
        if (r.sent.back().rate != extra) {
          r.sent.push_back({t + h, extra});
        }
      }
    }
    t += plant.period_s;
  }
  return r;
}

}  // namespace

TEST_CASE(
    "latency probe: a pure delay, or a delay and a ramp, is found to within 2 ms, also between "
    "odometry periods, and the ramp's acceleration within 3 %") {
  const double none = std::numeric_limits<double>::infinity();
  for (const double accel : {none, 2.0, 5.0, 10.0}) {
    for (const double latency : {0.0, 0.05, 0.1, 0.13, 0.2, 0.25, 0.41}) {
      Plant plant;
      plant.latency_s = latency;
      plant.accel_rad_s2 = accel;
      const Run r = run(plant, LatencyProbeParams{});
      INFO("latency " << latency << ", accel " << accel);
      REQUIRE(r.probe.done());
      CHECK(r.probe.problems().empty());
      const LatencyReport rep = r.probe.report();
      CHECK(rep.steps == 10);
      CHECK(rep.measured == 10);
      CHECK(rep.latency_s.median == Approx(latency).margin(0.002));
      CHECK(rep.latency_s.max - rep.latency_s.min < (accel == none ? 0.002 : 0.004));
      CHECK(rep.recommended_latency_s() == Approx(latency).margin(0.002));
      if (accel == none) {
        CHECK(rep.limited == 0);  // a step: no limit measured
        CHECK(!rep.limit_measured());
        CHECK(rep.recommended_angular_accel_deg_s2() == 0.0);
      } else {
        CHECK(rep.limited == 10);
        REQUIRE(rep.limit_measured());
        CHECK(1.0 / rep.ramp_s_per_rad_s.median == Approx(accel).epsilon(0.03));
        CHECK(rep.recommended_angular_accel_deg_s2() ==
              Approx(qrecover::rad_to_deg(accel)).epsilon(0.03));
      }
    }
  }
}

TEST_CASE(
    "latency probe: at 20 Hz odometry a damaged base (bias against the ramp, motor ratio) is found "
    "to within 2 ms and its acceleration within 3 %") {
  for (const double step : {0.5, 1.0}) {
    for (const double latency : {0.06, 0.14}) {
      Plant plant;
      plant.latency_s = latency;
      plant.accel_rad_s2 = 5.0;
      plant.period_s = 0.05;
      plant.bias_rad_s = deg_to_rad(-3.0);  // against every other step's ramp
      plant.gain = 0.9;
      LatencyProbeParams params;
      params.turn_rate_rad_s = step;
      const Run r = run(plant, params);
      INFO("step " << step << " rad/s, latency " << latency);
      REQUIRE(r.probe.done());
      const LatencyReport rep = r.probe.report();
      CHECK(rep.measured == 10);
      CHECK(rep.latency_s.min == Approx(latency).margin(0.002));
      CHECK(rep.latency_s.max == Approx(latency).margin(0.002));
      REQUIRE(rep.limit_measured());
      CHECK(1.0 / rep.ramp_s_per_rad_s.median == Approx(5.0).epsilon(0.03));
    }
  }
}

TEST_CASE(
    "latency probe: under turn noise at 20 Hz the dead time is not late, and 10 of 10 seeds are "
    "within 15 ms and 15 %") {
  // Fitted per step with its own jump, the onset came out 9-10 ms late on average here (a later
  // onset with a jump up to the ramp fits the noisy readings almost as well).
  for (const double latency : {0.06, 0.14}) {
    for (const double bias_deg_s : {0.0, -3.0}) {
      double sum = 0.0;
      constexpr unsigned seeds = 10;
      for (unsigned seed = 1; seed <= seeds; ++seed) {
        Plant plant;
        plant.latency_s = latency;
        plant.accel_rad_s2 = 5.0;
        plant.period_s = 0.05;
        plant.noise_rad_s = deg_to_rad(2.0);
        plant.bias_rad_s = deg_to_rad(bias_deg_s);
        plant.gain = bias_deg_s == 0.0 ? 1.0 : 0.9;
        plant.seed = seed;
        const Run r = run(plant, LatencyProbeParams{});
        const LatencyReport rep = r.probe.report();
        INFO("latency " << latency << ", bias " << bias_deg_s << ", seed " << seed);
        CHECK(rep.latency_s.median == Approx(latency).margin(0.015));
        REQUIRE(rep.limit_measured());
        CHECK(1.0 / rep.ramp_s_per_rad_s.median == Approx(5.0).epsilon(0.15));
        sum += rep.latency_s.median - latency;
      }
      INFO("latency " << latency << ", bias " << bias_deg_s);
      CHECK(std::fabs(sum / seeds) < 0.003);
    }
  }
}

TEST_CASE("latency probe: two readings stamped 0.1 ms apart change neither estimate") {
  // The fit's grid follows the typical odometry interval, not the shortest: a 0.1 ms pair once
  // made one step's analysis take minutes inside the odometry callback.
  Plant plant;
  plant.latency_s = 0.2;
  plant.accel_rad_s2 = 5.0;
  plant.close_pairs = true;
  const Run r = run(plant, LatencyProbeParams{});
  REQUIRE(r.probe.done());
  const LatencyReport rep = r.probe.report();
  CHECK(rep.measured == 10);
  CHECK(rep.latency_s.median == Approx(0.2).margin(0.003));
  REQUIRE(rep.limit_measured());
  CHECK(1.0 / rep.ramp_s_per_rad_s.median == Approx(5.0).epsilon(0.05));
}

TEST_CASE("latency probe: a ramp too fast for the odometry rate is no limit measured") {
  // 0.5 rad/s at 50 rad/s^2: 10 ms, half an odometry period.
  Plant plant;
  plant.latency_s = 0.2;
  plant.accel_rad_s2 = 50.0;
  LatencyProbeParams params;
  params.turn_rate_rad_s = 0.5;
  const Run r = run(plant, params);
  const LatencyReport rep = r.probe.report();
  CHECK(rep.measured == 10);
  CHECK(rep.limited == 0);
  CHECK(!rep.limit_measured());
  CHECK(rep.recommended_angular_accel_deg_s2() == 0.0);
  for (const StepResponse& s : r.probe.measured()) {
    CHECK(s.ramp_readings < min_ramp_readings);
    CHECK(std::isinf(s.accel_rad_s2()));
  }
  // Within the ramp's half width of the true dead time.
  CHECK(rep.latency_s.median == Approx(0.2).margin(0.006));
}

TEST_CASE(
    "latency probe: bias, motor ratio and turn noise move neither estimate, with or without "
    "a limit") {
  // As in the fake Magni, the bias acts only while the motors drive: under a limit, a jump at
  // the onset, against the step or with it.
  const double none = std::numeric_limits<double>::infinity();
  Plant plant;
  plant.latency_s = 0.2;
  plant.gain = 0.9;
  plant.bias_rad_s = deg_to_rad(-10.0);
  plant.noise_rad_s = deg_to_rad(3.0);
  for (const double accel : {none, 5.0}) {
    plant.accel_rad_s2 = accel;
    for (unsigned seed = 1; seed <= 5; ++seed) {
      plant.seed = seed;
      const Run r = run(plant, LatencyProbeParams{});
      INFO("accel " << accel << ", seed " << seed);
      CHECK(r.probe.problems().empty());
      const LatencyReport rep = r.probe.report();
      CHECK(rep.latency_s.median == Approx(0.2).margin(0.01));
      REQUIRE(rep.limit_measured() == (accel != none));
      if (accel != none) {
        // 5 readings on each ramp, 3 deg/s of noise on each: seeds 1-5 within 13 %, 30 within
        // 25 %.
        CHECK(1.0 / rep.ramp_s_per_rad_s.median == Approx(accel).epsilon(0.15));
      }
    }
  }
}

TEST_CASE("latency probe: still, then steps of alternating sign, then still") {
  LatencyProbeParams p;
  p.steps = 4;
  p.turn_rate_rad_s = 0.4;
  const Run r = run(Plant{}, p);
  REQUIRE(r.sent.size() == 9);  // 0, +, 0, -, 0, +, 0, -, 0
  for (std::size_t i = 0; i < r.sent.size(); ++i) {
    const double expected = i % 2 == 0 ? 0.0 : (i % 4 == 1 ? 0.4 : -0.4);
    CHECK(r.sent[i].rate == expected);
  }
  CHECK(r.sent[1].t - r.sent[0].t == Approx(p.settle_s).margin(0.021));
  CHECK(r.sent[2].t - r.sent[1].t == Approx(p.hold_s).margin(0.021));
  CHECK(r.probe.done());
  LatencyProbe after = r.probe;
  CHECK(after.on_odometry(5000.0, 0.0) == 0.0);
}

TEST_CASE("latency probe: no response, no standstill and a latency beyond the windows are named") {
  SECTION("motors that do not turn") {
    Plant plant;
    plant.gain = 0.0;
    const Run r = run(plant, LatencyProbeParams{});
    CHECK(r.probe.report().measured == 0);
    REQUIRE(r.probe.problems().size() == 10);
    CHECK(r.probe.problems()[0].find("step 1: the turn rate did not follow") == 0);
  }
  SECTION("a robot that turns while it should stand still") {
    Plant plant;
    plant.rest_rate_rad_s = 0.2;
    const Run r = run(plant, LatencyProbeParams{});
    CHECK(r.probe.report().measured == 0);
    REQUIRE(!r.probe.problems().empty());
    CHECK(r.probe.problems()[0].find("not at standstill") != std::string::npos);
  }
  SECTION("a latency, or a latency and a ramp, longer than half the step") {
    Plant late;
    late.latency_s = 0.5;
    Plant slow;
    slow.latency_s = 0.1;
    slow.accel_rad_s2 = 1.0;  // 0.5 s of ramp
    for (const Plant& plant : {late, slow}) {
      LatencyProbeParams p;
      p.hold_s = 0.8;
      const Run r = run(plant, p);
      INFO("latency " << plant.latency_s << ", accel " << plant.accel_rad_s2);
      CHECK(r.probe.report().measured == 0);
      REQUIRE(!r.probe.problems().empty());
      CHECK(r.probe.problems()[0].find("raise hold_s") != std::string::npos);
    }
  }
  SECTION("a reading whose stamp does not advance is ignored") {
    LatencyProbe probe(LatencyProbeParams{});
    CHECK(probe.on_odometry(10.0, 0.0) == 0.0);
    CHECK(probe.on_odometry(10.0, 1.0) == 0.0);
    CHECK(probe.on_odometry(9.0, 1.0) == 0.0);
    CHECK(probe.steps_done() == 0);
  }
}

TEST_CASE("latency probe: its parameters are checked, naming the field") {
  const auto message = [](const LatencyProbeParams& p) {
    try {
      p.validate();
    } catch (const qrecover::InvalidParameter& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  LatencyProbeParams p;
  CHECK(message(p).empty());
  p.steps = 0;
  CHECK(message(p).find("LatencyProbeParams.steps") != std::string::npos);
  p = {};
  p.turn_rate_rad_s = -1.0;
  CHECK(message(p).find("LatencyProbeParams.turn_rate_rad_s") != std::string::npos);
  p = {};
  p.hold_s = std::nan("");
  CHECK(message(p).find("LatencyProbeParams.hold_s") != std::string::npos);
  CHECK_THROWS_AS(LatencyProbe(p), qrecover::InvalidParameter);
  p = {};
  p.max_steps = p.steps - 1;
  CHECK(message(p).find("LatencyProbeParams.max_steps") != std::string::npos);
  p = {};
  p.target_interval_s = 0.0;
  CHECK(message(p).find("LatencyProbeParams.target_interval_s") != std::string::npos);
}

TEST_CASE("latency probe: the median's 95 % interval is the order statistics n/2 -+ 0.98 sqrt(n)") {
  CHECK(median_interval({}).half_width() == 0.0);
  const Interval one = median_interval({0.1});
  CHECK(one.lo == 0.1);
  CHECK(one.hi == 0.1);
  // n = 10: ranks floor(5 - 3.10) = 1 and ceil(5 + 3.10) = 9, in any order of the values.
  const Interval ten = median_interval({10, 3, 1, 9, 2, 8, 4, 7, 5, 6});
  CHECK(ten.lo == 1.0);
  CHECK(ten.hi == 9.0);
  // n = 20: ranks 5 and 15.
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) {
    twenty.push_back(i);
  }
  const Interval t = median_interval(twenty);
  CHECK(t.lo == 5.0);
  CHECK(t.hi == 15.0);
}

TEST_CASE(
    "latency probe: a noisy 20 Hz odometry gets more steps, in pairs, until the dead time's "
    "interval is narrow or max_steps") {
  Plant plant;
  plant.latency_s = 0.14;
  plant.accel_rad_s2 = 5.0;
  plant.period_s = 0.05;
  plant.noise_rad_s = deg_to_rad(2.0);
  LatencyProbeParams params;
  params.turn_rate_rad_s = 1.0;
  const Run r = run(plant, params);
  REQUIRE(r.probe.done());
  const LatencyReport rep = r.probe.report();
  INFO("steps " << rep.steps << ", interval " << rep.latency_interval_s.lo << " .. "
                << rep.latency_interval_s.hi);
  CHECK(rep.steps > params.steps);  // ten were not enough for +-10 ms with this noise
  CHECK(rep.steps <= params.max_steps);
  CHECK((rep.steps == params.max_steps ||
         (rep.steps % 2 == 0 && rep.latency_interval_s.half_width() <= params.target_interval_s)));
  CHECK(rep.latency_interval_s.lo <= rep.latency_s.median);
  CHECK(rep.latency_s.median <= rep.latency_interval_s.hi);

  // Without noise every step agrees: the first ten are enough.
  plant.noise_rad_s = 0.0;
  CHECK(run(plant, params).probe.report().steps == params.steps);
}
