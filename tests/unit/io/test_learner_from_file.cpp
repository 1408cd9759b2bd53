// A learner restored from its file alone: the config it was saved with (every hyperparameter,
// the edges and actions in degrees exactly, the limits), its table, episode count and trim, as
// the trainer type the program names; a file that type cannot hold is refused naming both.
#include <qrecover/config/presets.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/io/learner_file.hpp>
#include <qrecover/training/session.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/temp_file.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <filesystem>
#include <string>

using Catch::Matchers::Contains;
namespace fs = std::filesystem;
using qrecover::LearnerConfig;
using qrecover::presets::BestTrainer;

namespace {

fs::path temp_file(const char* name) {
  return qrecover_test::temp_file("qrecover-from-file", name);
}

/// best with a latency, limits and a few fields off their defaults: each must come back.
LearnerConfig saved_config() {
  LearnerConfig c = qrecover::presets::best(0.15);
  c.angular_accel_deg_s2 = 286.5;
  c.linear_accel_m_s2 = 1.1;
  c.learning.gamma = 0.6;
  c.trim_window_deg = 15.0;
  return c;
}

}  // namespace

TEST_CASE("a learner file alone gives back its config, table, trim and limits, then acts") {
  const LearnerConfig config = saved_config();
  auto trained = qrecover::presets::best_trainer(config, 5);
  qrecover_test::ToyRobot robot;
  const auto line = qrecover::StraightLine::from_pose({});
  qrecover::SessionParams session;
  session.episodes = 6;
  qrecover::run_session(trained, robot, line, session);
  const fs::path file = temp_file("best.qtable");
  qrecover::io::save_learner(file, config, trained);

  auto loaded = qrecover::io::load_learner<BestTrainer>(file);
  CHECK(loaded.notes.empty());
  const LearnerConfig& c = loaded.config;
  CHECK(c.name == "best");
  CHECK(c.bin_edges_deg == config.bin_edges_deg);  // 2.5 degrees exactly, not an ulp off
  CHECK(c.actions_deg_s == config.actions_deg_s);
  CHECK(c.latency_s == 0.15);
  CHECK(c.angular_accel_deg_s2 == 286.5);
  CHECK(c.linear_accel_m_s2 == 1.1);
  CHECK(c.learning.gamma == 0.6);
  CHECK(c.trim_window_deg == 15.0);
  CHECK(c.predict_state);
  CHECK(c.exploit_tried_only);
  CHECK(c.adaptation.window_steps == config.adaptation.window_steps);
  CHECK(qrecover::io::learner_meta(c, 6).hyperparameters ==
        qrecover::io::learner_meta(config, 6).hyperparameters);

  BestTrainer& restored = loaded.trainer;
  CHECK(restored.training_episodes() == trained.training_episodes());
  CHECK(restored.table().values() == trained.table().values());
  CHECK(restored.table().visit_counts() == trained.table().visit_counts());
  CHECK(restored.trim().rate_rad_s() == trained.trim().rate_rad_s());
  CHECK(trained.trim().rate_rad_s() != 0.0);
  CHECK(restored.params().latency_s == 0.15);
  CHECK(restored.params().acceleration.angular_rad_s2 ==
        trained.params().acceleration.angular_rad_s2);

  // Acting: the same commands as the trainer that learnt the table.
  trained.begin_acting();
  restored.begin_acting();
  for (const double y : {0.0, 0.05, -0.1, 0.2}) {
    const qrecover::Pose2D pose{0.5, y, -2.0 * y};
    CHECK(restored.act(pose, line) == trained.act(pose, line));
  }
}

TEST_CASE("a learner file the named type cannot hold is refused naming the file and the field") {
  const fs::path file = temp_file("best-as-optimized.qtable");
  const LearnerConfig config = qrecover::presets::best(0.15);
  qrecover::io::save_learner(file, config, qrecover::presets::best_trainer(config));
  const std::string refusal = qrecover_test::message_of<qrecover::io::TableFileError>(
      [&] { qrecover::io::load_learner<qrecover::presets::OptimizedTrainer>(file); });
  CHECK_THAT(refusal, Contains(file.string()) && Contains("LearnerConfig.explorer = count-bonus"));
  // The tools' run-time trainer takes any file.
  const auto saved = qrecover::io::load_learner<
      qrecover::ConfigTrainer<qrecover::CountBonusExplorer, qrecover::VisitCountRate>>(file);
  CHECK(saved.config.latency_s == 0.15);
  CHECK_THAT(qrecover_test::message_of<qrecover::io::FileError>(
                 [&] { qrecover::io::load_learner<BestTrainer>(temp_file("absent.qtable")); }),
             Contains("absent.qtable"));
}

TEST_CASE("a bin edge that differs is named in degrees too, the unit of the configuration") {
  const fs::path file = temp_file("edges.qtable");
  const LearnerConfig config = qrecover::presets::best(0.15);
  qrecover::io::save_learner(file, config, qrecover::presets::best_trainer(config));
  LearnerConfig moved = config;
  moved.bin_edges_deg[4] = -3.0;  // -2.5 in the file
  auto running = qrecover::presets::best_trainer(moved);
  CHECK_THAT(qrecover_test::message_of<qrecover::io::TableFileError>(
                 [&] { qrecover::io::load_learner(file, moved, running); }),
             Contains("bin edge 4 is") && Contains("(-2.5 deg) in the file") &&
                 Contains("(-3 deg) in the running config"));
}
