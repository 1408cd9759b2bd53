// Named learner configurations, the trainer dispatch, the PI baseline, seed derivation and the
// experiment statistics.
#include "qrecover_sim/scenario.hpp"

#include "qrecover_sim/pi_baseline.hpp"
#include "qrecover_sim/sim_robot.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover/config/presets.hpp"
#include "qrecover/config/with_trainer.hpp"
#include "qrecover/training/statistics.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string_view>
#include <type_traits>
#include <vector>

using namespace qrecover;
using namespace qrecover::sim;

TEST_CASE("named configurations are the seed's", "[learners]") {
  const LearnerConfig basic = presets::by_name("basic");
  CHECK(basic.explorer == ExplorerKind::random);
  CHECK(basic.rate == RateKind::episode_decay);
  CHECK(basic.learning.gamma == 0.0);
  CHECK(basic.state_count() == 10);
  CHECK(basic.action_count() == 9);
  // 0.5 for two training episodes, then 0.1 lower every second one, floor 0.1.
  const double expected[] = {0.5, 0.5, 0.4, 0.4, 0.3, 0.3, 0.2, 0.2, 0.1, 0.1, 0.1, 0.1};
  for (std::size_t e = 0; e < 12; ++e) {
    CHECK(basic.decay_rate.alpha(e, 0) == Approx(expected[e]));
  }
  const LearnerConfig optimized = presets::by_name("optimized");
  CHECK(optimized.explorer == ExplorerKind::least_visited);
  CHECK(optimized.rate == RateKind::visit_count);
  CHECK(optimized.learning.gamma == 0.5);
  CHECK(optimized.visit_rate.alpha(0, 0) == 1.0);
  CHECK(optimized.visit_rate.alpha(0, 3) == Approx(0.25));
  CHECK_THROWS_WITH(presets::by_name("nosuch"), Catch::Contains("basic, optimized"));
}

TEST_CASE("invalid configurations name the field", "[learners]") {
  LearnerConfig c = presets::basic();
  c.bin_edges_deg = {0, -5};
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("bin_edges_deg[1]"));
  c = presets::basic();
  c.learning.gamma = 1.5;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("gamma"));
  c = presets::basic();
  c.actions_deg_s.clear();
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("actions_deg_s"));
}

TEST_CASE("with_trainer builds the concrete trainer the configuration names", "[learners]") {
  const EpisodeSettings episode;
  const auto explorer_of = [&](const LearnerConfig& c) {
    return with_trainer(c, trainer_params(c, episode, 1), [](auto& trainer) {
      using T = std::decay_t<decltype(trainer)>;
      if (std::is_same_v<typename T::Explorer, UniformRandomExplorer> &&
          std::is_same_v<typename T::Rate, EpisodeDecayRate>) {
        return 1;
      }
      if (std::is_same_v<typename T::Explorer, LeastVisitedExplorer> &&
          std::is_same_v<typename T::Rate, VisitCountRate>) {
        return 2;
      }
      if (std::is_same_v<typename T::Explorer, EpsilonGreedyExplorer> &&
          std::is_same_v<typename T::Rate, ConstantRate>) {
        return 3;
      }
      return 0;
    });
  };
  CHECK(explorer_of(presets::basic()) == 1);
  CHECK(explorer_of(presets::optimized()) == 2);
  LearnerConfig custom = presets::optimized();
  custom.explorer = ExplorerKind::epsilon_greedy;
  custom.rate = RateKind::constant;
  CHECK(explorer_of(custom) == 3);

  custom.bin_edges_deg = {-10, 0, 10};
  custom.actions_deg_s = {-20, 0, 20};
  custom.learning.gamma = 0.25;
  custom.angle.lookahead_m = 0.8;
  with_trainer(custom, trainer_params(custom, episode, 1), [](auto& trainer) {
    CHECK(trainer.table().states() == 4);
    CHECK(trainer.table().actions() == 3);
    CHECK(trainer.params().learning.gamma == 0.25);
    CHECK(trainer.params().angle.lookahead_m == 0.8);
    CHECK(trainer.actions()[2].angular == Approx(deg_to_rad(20.0)));
  });
}

TEST_CASE("the PI baseline holds the line against a -10 deg/s bias", "[pi]") {
  Scenario scenario;  // bias -10 deg/s, 0.2 m/s, 0.2 s
  SimRobot robot(scenario.sim_params(1));
  PiController pi(PiGains{}, scenario.period_s);
  PiEpisodeSettings s;
  const EpisodeSummary summary = run_pi_episode(robot, Scenario::path(), pi, s);
  CHECK(summary.end == EpisodeEnd::terminated);
  CHECK(summary.passed);
  CHECK(summary.window_rms_cross_track_m < 0.005);
  // The integral ends up cancelling the bias: +10 deg/s of steady correction.
  CHECK(PiGains{}.ki * pi.integral() == Approx(deg_to_rad(10.0)).epsilon(0.05));
}

TEST_CASE("PI anti-windup: the integral does not grow while saturated", "[pi]") {
  PiController pi(PiGains{2.0, 4.0, 50.0}, 0.2);
  const double big = deg_to_rad(60.0);  // kp * a alone exceeds the limit
  double out = 0.0;
  for (int i = 0; i < 50; ++i) {
    out = pi.update(big);
  }
  CHECK(out == Approx(deg_to_rad(50.0)));
  CHECK(pi.integral() == 0.0);
  // Small errors integrate normally.
  PiController small(PiGains{2.0, 4.0, 50.0}, 0.2);
  small.update(0.01);
  small.update(0.01);
  CHECK(small.integral() == Approx(0.004));
  CHECK_THROWS_WITH(PiController(PiGains{-1.0, 0.0, 50.0}, 0.2), Catch::Contains("PiGains.kp"));
}

TEST_CASE("run seeds are a pure function of (base, index, stream)", "[experiment]") {
  CHECK(derive_seed(1, 0, robot_stream) == derive_seed(1, 0, robot_stream));
  std::set<std::uint64_t> seen;
  for (std::uint64_t base : {0ULL, 1ULL, 2ULL}) {
    for (std::uint64_t i = 0; i < 100; ++i) {
      seen.insert(derive_seed(base, i, robot_stream));
      seen.insert(derive_seed(base, i, learner_stream));
    }
  }
  CHECK(seen.size() == 600);
}

TEST_CASE("experiment statistics", "[experiment]") {
  const std::vector<double> v{4, 1, 3, 2};
  CHECK(stats::median(v) == 2.5);
  CHECK(stats::quantile(v, 0.9) == Approx(3.7));
  CHECK(stats::quantile({2, 2, 2, 2, 2, 2, 2, 2, 2, 10}, 0.9) == Approx(2.8));
  CHECK(stats::mean(v) == 2.5);
  CHECK(stats::stddev(v) == Approx(1.2909944));
  const stats::Interval ci = stats::mean_ci95(v);
  CHECK(ci.lo == Approx(2.5 - 1.959964 * 1.2909944 / 2.0));
  CHECK(ci.hi == Approx(2.5 + 1.959964 * 1.2909944 / 2.0));
  CHECK(std::isnan(stats::median({})));
  // Wilson interval for 8 of 10: [0.4902, 0.9433].
  const stats::Interval w = stats::wilson_ci95(8, 10);
  CHECK(w.lo == Approx(0.4902).margin(1e-4));
  CHECK(w.hi == Approx(0.9433).margin(1e-4));
  CHECK(stats::wilson_ci95(0, 10).lo == 0.0);
  CHECK(stats::wilson_ci95(10, 10).hi == Approx(1.0));
  CHECK(stats::wilson_ci95(10, 10).lo == Approx(0.7225).margin(1e-4));
}

TEST_CASE("the scenario maps flags onto the simulator", "[experiment]") {
  Scenario s;
  s.bias_deg_s = 15.0;
  s.latency_steps = 2;
  s.change_at_episode = 7;
  s.bias_after_deg_s = -5.0;
  const SimParams p = s.sim_params(9);
  CHECK(p.damage.bias_rad_s == Approx(deg_to_rad(15.0)));
  CHECK(p.damage.latency_s == 2 * s.period_s);  // whole periods, exactly
  REQUIRE(p.change.has_value());
  CHECK(p.change->at_training_episode == 7);
  CHECK(p.change->after.bias_rad_s == Approx(deg_to_rad(-5.0)));
  CHECK(p.change->after.latency_s == 2 * s.period_s);
  s.latency_steps = 0;
  s.latency_s = 0.13;
  CHECK(s.sim_params(9).damage.latency_s == 0.13);
  const SimParams final_damage = s.sim_params(9, true);
  CHECK(final_damage.damage.bias_rad_s == Approx(deg_to_rad(-5.0)));
  CHECK_FALSE(final_damage.change.has_value());
  CHECK(s.step_cap() == 300);
  s.period_s = 0.5;
  CHECK(s.step_cap() == 120);
}

TEST_CASE("the scenario's summary names the bias and every damage that is not healthy",
          "[experiment]") {
  Scenario s;
  CHECK(s.damage_summary() == "bias -10 deg/s");
  s.latency_s = 0.2;
  s.motor_ratio = 0.9;
  s.odom_yaw_drift_deg_per_m = -1.5;
  s.magni_limits = true;
  CHECK(s.damage_summary() ==
        "bias -10 deg/s, latency 0.2 s, motor ratio 0.9, odometry drift -1.5 deg/m, Magni "
        "acceleration limits");
}

TEST_CASE("a damage after a change not given is the damage it replaces", "[experiment]") {
  Scenario s;
  s.bias_deg_s = 7.0;
  s.motor_ratio = 0.8;
  s.bias_after_deg_s = -3.0;
  complete_change(s,
                  [](const auto& f) { return std::string_view(f.name.key) == "bias_after_deg_s"; });
  CHECK(s.bias_after_deg_s == -3.0);
  CHECK(s.motor_ratio_after == 0.8);
  CHECK(after_change_names([](const auto& n) { return n.flag; }) ==
        "--bias-after-deg-s or --motor-ratio-after");
}

TEST_CASE("the simulated latency is bounded by the most a learner can be told", "[experiment]") {
  // qrecover-sim tells the learner the simulated latency: a longer one could never run.
  std::optional<Bounds> told;
  for_each_learner_field([&](const auto& f) {
    if (std::string_view(f.name.key) == "latency_s") {
      told = f.bounds;
    }
  });
  REQUIRE(told.has_value());
  const Bounds simulated = scenario_field("latency_s").bounds;
  CHECK(simulated.lo == told->lo);
  CHECK(simulated.hi == told->hi);
  CHECK(simulated.hi == DamageParams::max_latency_s);
}
