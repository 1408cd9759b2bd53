// One call to save a trained learner, one to restore it; what defines it is in the file and a
// table that means something else is refused naming the difference.
#include <qrecover/config/presets.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/io/learner_file.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/temp_file.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <utility>
#include <vector>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using qrecover::LearnerConfig;

namespace {

fs::path temp_file(const char* name) { return qrecover_test::temp_file("qrecover-learner", name); }

std::string contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

qrecover::TrainerParams params_of(const LearnerConfig& c) {
  return qrecover::trainer_params(c, {}, 11);
}

/// Trains `c` for a few episodes on the toy robot and saves it to `file`.
void train_and_save(const LearnerConfig& c, const fs::path& file, std::size_t episodes = 3) {
  qrecover::with_trainer(c, params_of(c), [&](auto& trainer) {
    qrecover_test::ToyRobot robot;
    const qrecover::StraightLine line({0.0, 0.0}, 0.0);
    for (std::size_t i = 0; i < episodes; ++i) {
      trainer.run_episode(robot, line, qrecover::EpisodeMode::train);
    }
    qrecover::io::save_learner(file, c, trainer);
    return 0;
  });
}

}  // namespace

TEST_CASE("save_learner and load_learner round-trip table, visits and training episodes") {
  const fs::path file = temp_file("roundtrip.qtable");
  const LearnerConfig c = qrecover::presets::optimized();
  train_and_save(c, file);
  qrecover::with_trainer(c, params_of(c), [&](auto& saved) {
    // the same training again, to compare with what the file restores
    qrecover_test::ToyRobot robot;
    const qrecover::StraightLine line({0.0, 0.0}, 0.0);
    for (int i = 0; i < 3; ++i) {
      saved.run_episode(robot, line, qrecover::EpisodeMode::train);
    }
    return qrecover::with_trainer(c, params_of(c), [&](auto& fresh) {
      const auto restored = qrecover::io::load_learner(file, c, fresh);
      REQUIRE(restored.has_value());
      CHECK(restored->training_episodes == 3);
      CHECK(restored->notes.empty());
      CHECK(fresh.training_episodes() == 3);
      CHECK(fresh.table().values() == saved.table().values());
      CHECK(fresh.table().visit_counts() == saved.table().visit_counts());
      return 0;
    });
  });
}

TEST_CASE("load_learner without a file restores nothing and leaves the trainer as it was") {
  const LearnerConfig c = qrecover::presets::basic();
  qrecover::with_trainer(c, params_of(c), [&](auto& trainer) {
    CHECK_FALSE(qrecover::io::load_learner(temp_file("absent.qtable"), c, trainer).has_value());
    CHECK(trainer.training_episodes() == 0);
    CHECK(trainer.table().total_visits() == 0);
    return 0;
  });
}

TEST_CASE("every hyperparameter of the config is in the file") {
  LearnerConfig c = qrecover::presets::optimized();
  c.explorer = qrecover::ExplorerKind::epsilon_greedy;
  c.epsilon = {0.4, 0.8, 0.05};
  c.reward = qrecover::RewardKind::combined_angle;
  c.reward_scale_deg = 2.5;
  c.latency_s = 0.15;
  c.predict_state = true;
  c.convergence.greedy_after_passes = 3;
  c.adaptation = qrecover::AdaptationParams{qrecover::ChangeSignal::td_error, 70, 4.5, 0.25, 0.75};
  const fs::path file = temp_file("hyper.qtable");
  train_and_save(c, file, 1);
  const std::string text = contents(file);
  for (const char* expected : {"epsilon-greedy",
                               "epsilon_start",
                               "0.4",
                               "epsilon_decay",
                               "epsilon_min",
                               "visit-count",
                               "omega",
                               "alpha_min",
                               "gamma",
                               "lookahead_m",
                               "combined-angle",
                               "reward_scale_deg",
                               "2.5",
                               "recovery_steps",
                               "state: angle",
                               "latency_s: 0.15",
                               "predict_state: on",
                               "delay_reward: off",
                               "exploit_tried_only: off",
                               "greedy_after_passes: 3",
                               "restore_best: off",
                               "change_signal: td-error",
                               "change_window_steps: 70",
                               "change_threshold: 4.5",
                               "reopen_keep_visits: 0.25",
                               "reopen_keep_values: 0.75"}) {
    INFO(expected);
    CHECK_THAT(text, Contains(expected));
  }
}

TEST_CASE("a table that means something else is refused, naming the difference") {
  const fs::path file = temp_file("meaning.qtable");
  const LearnerConfig saved = qrecover::presets::optimized();
  train_and_save(saved, file);
  const std::string before = contents(file);

  const auto refusal = [&](LearnerConfig other) {
    return qrecover::with_trainer(other, params_of(other), [&](auto& trainer) {
      std::string message;
      try {
        qrecover::io::load_learner(file, other, trainer);
      } catch (const qrecover::io::TableFileError& e) {
        message = e.what();
      }
      CHECK(trainer.training_episodes() == 0);  // untouched
      CHECK(trainer.table().total_visits() == 0);
      return message;
    });
  };
  LearnerConfig edges = saved;
  edges.bin_edges_deg[4] = 1.0;
  CHECK_THAT(refusal(edges), Contains(file.string()) && Contains("bin edge 4"));
  LearnerConfig actions = saved;
  actions.actions_deg_s.back() = 45.0;
  CHECK_THAT(refusal(actions), Contains("action 8"));
  CHECK_THAT(refusal(qrecover::presets::basic()), Contains("config 'optimized'"));
  CHECK(contents(file) == before);  // the file is never modified
}

TEST_CASE("a table learnt at another speed is refused unless told to use it there") {
  const fs::path file = temp_file("speed.qtable");
  const LearnerConfig saved = qrecover::presets::optimized();
  train_and_save(saved, file);
  const std::string before = contents(file);
  LearnerConfig faster = saved;
  faster.speed_m_s = 0.35;
  qrecover::with_trainer(faster, params_of(faster), [&](auto& trainer) {
    CHECK_THROWS_WITH(qrecover::io::load_learner(file, faster, trainer),
                      Contains("learnt at 0.2 m/s, the running config drives at 0.35 m/s"));
    CHECK(trainer.table().total_visits() == 0);
    const auto restored =
        qrecover::io::load_learner(file, faster, trainer, qrecover::io::OtherSpeed::use);
    REQUIRE(restored.has_value());
    REQUIRE(restored->notes.size() == 1);
    CHECK_THAT(restored->notes[0], Contains("learnt at 0.2 m/s and is used at 0.35 m/s"));
    CHECK(trainer.table().total_visits() > 0);
    CHECK(trainer.actions()[0].linear == Approx(0.35));  // the running speed drives
    return 0;
  });
  // Other turn rates are another table at any speed.
  LearnerConfig other = faster;
  other.actions_deg_s.back() = 45.0;
  qrecover::with_trainer(other, params_of(other), [&](auto& trainer) {
    CHECK_THROWS_WITH(
        qrecover::io::load_learner(file, other, trainer, qrecover::io::OtherSpeed::use),
        Contains("action 8"));
    return 0;
  });
  CHECK(contents(file) == before);
}

TEST_CASE("the damage the lane measured is saved with the table and recalled at its speed") {
  const fs::path file = temp_file("lane.qtable");
  LearnerConfig c = qrecover::presets::best();  // a 5 cm lane
  c.predict_state = false;                      // the toy robot acts at once
  c.delay_reward = false;
  REQUIRE(c.lane.half_width_m > 0.0);
  qrecover::presets::BestTrainer trainer = qrecover::presets::best_trainer(c, 11);
  qrecover_test::ToyRobot robot(
      qrecover_test::ToyRobotParams{0.2, qrecover::deg_to_rad(-13.0), {}});
  const qrecover::StraightLine line({0.0, 0.0}, 0.0);
  trainer.run_episode(robot, line, qrecover::EpisodeMode::train);
  const std::optional<qrecover::MeasuredDamage> measured = trainer.lane().damage().measured();
  REQUIRE(measured.has_value());
  CHECK(measured->rate_rad_s == Approx(qrecover::deg_to_rad(-13.0)).margin(0.02));
  qrecover::io::save_learner(file, c, trainer);
  CHECK_THAT(contents(file), Contains("lane_damage_rad_s: "));

  qrecover::presets::BestTrainer fresh = qrecover::presets::best_trainer(c, 11);
  CHECK_FALSE(fresh.lane().damage().measured().has_value());
  REQUIRE(qrecover::io::load_learner(file, c, fresh).has_value());
  const std::optional<qrecover::MeasuredDamage> recalled = fresh.lane().damage().measured();
  REQUIRE(recalled.has_value());
  CHECK(recalled->rate_rad_s == measured->rate_rad_s);
  CHECK(recalled->turn_rad_s == measured->turn_rad_s);
  CHECK(recalled->spread_rad_s == Approx(measured->spread_rad_s));
  // Weighed as a young estimate, and kept when an acting run begins.
  CHECK(fresh.lane().damage().samples() == qrecover::TurnDamageEstimate::averaged_samples);
  fresh.begin_acting();
  CHECK(fresh.lane().damage().rate_rad_s() == measured->rate_rad_s);

  // At another speed too, said in the note: the estimate's first samples take in what differs.
  LearnerConfig faster = c;
  faster.speed_m_s = 0.35;
  qrecover::presets::BestTrainer other = qrecover::presets::best_trainer(faster, 11);
  const auto restored =
      qrecover::io::load_learner(file, faster, other, qrecover::io::OtherSpeed::use);
  REQUIRE(restored.has_value());
  REQUIRE(other.lane().damage().measured().has_value());
  CHECK(other.lane().damage().rate_rad_s() == measured->rate_rad_s);
  REQUIRE(restored->notes.size() == 1);
  CHECK_THAT(restored->notes[0], Contains("its trim, the lane's damage"));

  // Without a lane nothing is written: such files keep the older form.
  const fs::path plain = temp_file("no-lane.qtable");
  train_and_save(qrecover::presets::optimized(), plain);
  CHECK_THAT(contents(plain), !Contains("lane_damage_rad_s"));
}

TEST_CASE("other hyperparameters load, with a note naming each difference") {
  const fs::path file = temp_file("notes.qtable");
  const LearnerConfig saved = qrecover::presets::optimized();
  train_and_save(saved, file);
  LearnerConfig tuned = saved;
  tuned.learning.gamma = 0.9;
  tuned.visit_rate.alpha_min = 0.1;
  qrecover::with_trainer(tuned, params_of(tuned), [&](auto& trainer) {
    const auto restored = qrecover::io::load_learner(file, tuned, trainer);
    REQUIRE(restored.has_value());
    REQUIRE(restored->notes.size() == 2);
    CHECK_THAT(restored->notes[0] + restored->notes[1],
               Contains("gamma was 0.5 in the file, is 0.9 now") &&
                   Contains("alpha_min was 0 in the file, is 0.1 now"));
    return 0;
  });
}

TEST_CASE("a config that does not describe the trainer is refused on save and on load") {
  const fs::path file = temp_file("describe.qtable");
  const LearnerConfig c = qrecover::presets::optimized();
  LearnerConfig other = c;
  other.learning.gamma = 0.25;
  other.actions_deg_s[0] = -45.0;
  qrecover::with_trainer(c, params_of(c), [&](auto& trainer) {
    const auto message = [&](auto&& call) {
      try {
        call();
      } catch (const qrecover::io::TableFileError& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    CHECK_THAT(message([&] { qrecover::io::save_learner(file, other, trainer); }),
               Contains("does not describe this trainer") && Contains("gamma is 0.25") &&
                   Contains("action 0"));
    CHECK_FALSE(fs::exists(file));
    qrecover::io::save_learner(file, c, trainer);
    CHECK_THAT(message([&] { qrecover::io::load_learner(file, other, trainer); }),
               Contains("does not describe this trainer"));
    return 0;
  });
}

TEST_CASE("the header records of the named learners and of each branch stay as they are") {
  // Pinned: files written before must keep loading with the same notes, and scripts read
  // these keys. A change here is a format change (docs/reliability.md).
  using Records = std::vector<std::pair<std::string, std::string>>;
  const auto records = [](const LearnerConfig& c) {
    return qrecover::io::learner_meta(c, 0).hyperparameters;
  };
  CHECK(records(qrecover::presets::basic()) == Records{
                                                   {"explorer", "random"},
                                                   {"initial_value", "0"},
                                                   {"rate", "episode-decay"},
                                                   {"alpha_start", "0.5"},
                                                   {"alpha_end", "0.1"},
                                                   {"alpha_step", "0.1"},
                                                   {"alpha_every_episodes", "2"},
                                                   {"gamma", "0"},
                                                   {"lookahead_m", "0.5"},
                                                   {"reward", "centred-bin"},
                                                   {"recovery_steps", "3"},
                                                   {"lane_half_width_m", "0"},
                                                   {"state", "angle"},
                                                   {"latency_s", "0"},
                                                   {"predict_state", "off"},
                                                   {"delay_reward", "off"},
                                                   {"exploit_tried_only", "off"},
                                                   {"greedy_after_passes", "0"},
                                                   {"restore_best", "off"},
                                                   {"change_signal", "off"},
                                               });
  CHECK(records(qrecover::presets::optimized()) == Records{
                                                       {"explorer", "least-visited"},
                                                       {"initial_value", "0"},
                                                       {"rate", "visit-count"},
                                                       {"omega", "1"},
                                                       {"alpha_min", "0"},
                                                       {"gamma", "0.5"},
                                                       {"lookahead_m", "0.5"},
                                                       {"reward", "centred-bin"},
                                                       {"recovery_steps", "3"},
                                                       {"lane_half_width_m", "0"},
                                                       {"state", "angle"},
                                                       {"latency_s", "0"},
                                                       {"predict_state", "off"},
                                                       {"delay_reward", "off"},
                                                       {"exploit_tried_only", "off"},
                                                       {"greedy_after_passes", "0"},
                                                       {"restore_best", "off"},
                                                       {"change_signal", "off"},
                                                   });
  CHECK(records(qrecover::presets::best()) == Records{
                                                  {"explorer", "count-bonus"},
                                                  {"count_bonus", "1"},
                                                  {"initial_value", "0"},
                                                  {"rate", "visit-count"},
                                                  {"omega", "1"},
                                                  {"alpha_min", "0"},
                                                  {"gamma", "0.5"},
                                                  {"lookahead_m", "0.5"},
                                                  {"reward", "combined-angle"},
                                                  {"reward_scale_deg", "5"},
                                                  {"recovery_steps", "3"},
                                                  {"lane_half_width_m", "0.05"},
                                                  {"lane_learn_refusals", "on"},
                                                  {"state", "angle"},
                                                  {"latency_s", "0"},
                                                  {"predict_state", "on"},
                                                  {"delay_reward", "on"},
                                                  {"exploit_tried_only", "on"},
                                                  {"greedy_after_passes", "0"},
                                                  {"restore_best", "off"},
                                                  {"trim_gain", "10"},
                                                  {"trim_window_deg", "20"},
                                                  {"trim_limit_deg_s", "30"},
                                                  {"change_signal", "td-error"},
                                                  {"change_window_steps", "100"},
                                                  {"change_threshold", "3"},
                                                  {"reopen_keep_visits", "0.1"},
                                                  {"reopen_keep_values", "0.5"},
                                              });
  // The branches the presets do not take: epsilon-greedy, a constant rate, the combined-angle
  // reward, no recovery guard; directed with a trim and change detection.
  LearnerConfig e = qrecover::presets::basic();
  e.explorer = qrecover::ExplorerKind::epsilon_greedy;
  e.rate = qrecover::RateKind::constant;
  e.reward = qrecover::RewardKind::combined_angle;
  e.guard.enabled = false;
  CHECK(records(e) == Records{
                          {"explorer", "epsilon-greedy"},
                          {"epsilon_start", "0.3"},
                          {"epsilon_decay", "0.85"},
                          {"epsilon_min", "0.02"},
                          {"initial_value", "0"},
                          {"rate", "constant"},
                          {"alpha", "0.1"},
                          {"gamma", "0"},
                          {"lookahead_m", "0.5"},
                          {"reward", "combined-angle"},
                          {"reward_scale_deg", "5"},
                          {"recovery_steps", "off"},
                          {"lane_half_width_m", "0"},
                          {"state", "angle"},
                          {"latency_s", "0"},
                          {"predict_state", "off"},
                          {"delay_reward", "off"},
                          {"exploit_tried_only", "off"},
                          {"greedy_after_passes", "0"},
                          {"restore_best", "off"},
                          {"change_signal", "off"},
                      });
  LearnerConfig d = qrecover::presets::basic();
  d.explorer = qrecover::ExplorerKind::directed;
  d.trim_gain = 5;
  d.adaptation.signal = qrecover::ChangeSignal::td_error;
  CHECK(records(d) == Records{
                          {"explorer", "directed"},
                          {"count_bonus", "1"},
                          {"initial_value", "0"},
                          {"rate", "episode-decay"},
                          {"alpha_start", "0.5"},
                          {"alpha_end", "0.1"},
                          {"alpha_step", "0.1"},
                          {"alpha_every_episodes", "2"},
                          {"gamma", "0"},
                          {"lookahead_m", "0.5"},
                          {"reward", "centred-bin"},
                          {"recovery_steps", "3"},
                          {"lane_half_width_m", "0"},
                          {"state", "angle"},
                          {"latency_s", "0"},
                          {"predict_state", "off"},
                          {"delay_reward", "off"},
                          {"exploit_tried_only", "off"},
                          {"greedy_after_passes", "0"},
                          {"restore_best", "off"},
                          {"trim_gain", "5"},
                          {"trim_window_deg", "20"},
                          {"trim_limit_deg_s", "30"},
                          {"change_signal", "td-error"},
                          {"change_window_steps", "100"},
                          {"change_threshold", "3"},
                          {"reopen_keep_visits", "0"},
                          {"reopen_keep_values", "0.5"},
                      });
}

TEST_CASE("the acceleration limits are recorded only where the prediction uses them") {
  const auto has_record = [](const LearnerConfig& c, const std::string& key) {
    for (const auto& [k, v] : qrecover::io::learner_meta(c, 0).hyperparameters) {
      if (k == key) {
        return true;
      }
    }
    return false;
  };
  LearnerConfig best = qrecover::presets::best();
  best.latency_s = 0.2;
  best.linear_accel_m_s2 = 1.1;
  best.angular_accel_deg_s2 = 286.5;
  CHECK(has_record(best, "linear_accel_m_s2"));
  CHECK(has_record(best, "angular_accel_deg_s2"));
  CHECK(best.acceleration().angular_rad_s2 == Approx(5.0).epsilon(1e-3));
  LearnerConfig told_only = best;
  told_only.angular_accel_deg_s2 = 0.0;  // 0: no limit known
  CHECK(std::isinf(told_only.acceleration().angular_rad_s2));
  CHECK(has_record(told_only, "angular_accel_deg_s2"));  // the pair, as one record set
  LearnerConfig no_latency = best;
  no_latency.latency_s = 0.0;  // nothing in flight: nothing predicted
  CHECK_FALSE(has_record(no_latency, "linear_accel_m_s2"));
  LearnerConfig basic = qrecover::presets::basic();  // measures, never predicts
  basic.latency_s = 0.2;
  basic.linear_accel_m_s2 = 1.1;
  CHECK_FALSE(has_record(basic, "linear_accel_m_s2"));
  CHECK_FALSE(has_record(basic, "angular_accel_deg_s2"));
}
