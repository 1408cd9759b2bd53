// The learned trim on the simulated Magni: where the correction a bias needs falls between two
// of the nine turn rates, the switching between them settles off the line; the trim removes
// that offset, and it is what a resumed table continues with.
#include <qrecover/config/presets.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/io/learner_file.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>

using qrecover::deg_to_rad;
using qrecover::LearnerConfig;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

struct Outcome {
  double last_eval_rms_m = 0.0;
  double trim_rad_s = 0.0;
};

Outcome train(const LearnerConfig& config, double bias_deg_s, std::uint64_t seed) {
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(bias_deg_s);
  p.seed = seed;
  SimRobot robot(p);
  const qrecover::StraightLine path = robot.path();
  qrecover::EpisodeSettings episode;
  episode.record_steps = false;
  return qrecover::with_trainer(
      config, qrecover::trainer_params(config, episode, seed), [&](auto& trainer) {
        qrecover::SessionParams session;
        session.episodes = 5;
        session.eval_every = 1;
        Outcome out;
        const auto on_episode = [&](const qrecover::SessionEvent& e) {
          if (e.record.summary.mode == qrecover::EpisodeMode::evaluate) {
            out.last_eval_rms_m = e.record.summary.window_rms_cross_track_m;
          }
        };
        qrecover::run_session(trainer, robot, path, session, on_episode);
        out.trim_rad_s = trainer.trim().rate_rad_s();
        return out;
      });
}

}  // namespace

TEST_CASE("at a -13 deg/s bias the trim takes best's tracking from millimetres to below one") {
  LearnerConfig untrimmed = qrecover::presets::best(0.0);  // the simulated robot acts at once
  untrimmed.trim_gain = 0.0;
  double trimmed_sum = 0.0;
  double plain_sum = 0.0;
  constexpr int seeds = 8;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    CAPTURE(seed);
    const Outcome trimmed = train(qrecover::presets::best(0.0), -13.0, seed);
    const Outcome plain = train(untrimmed, -13.0, seed);
    CHECK(plain.trim_rad_s == 0.0);
    trimmed_sum += trimmed.last_eval_rms_m;
    plain_sum += plain.last_eval_rms_m;
    // A clockwise bias is met by a counter-clockwise trim, a few deg/s: not the whole bias,
    // only what centres the switching between two of the actions.
    CHECK(trimmed.trim_rad_s > deg_to_rad(0.5));
    CHECK(trimmed.trim_rad_s < deg_to_rad(13.0));
  }
  CHECK(plain_sum / seeds > 0.003);
  CHECK(trimmed_sum / seeds < 0.001);
}

TEST_CASE("the learned trim is saved with the table and restored on resume") {
  const LearnerConfig config = qrecover::presets::best(0.0);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "qrecover_test_trim.qtable";
  std::filesystem::remove(file);
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(-13.0);
  SimRobot robot(p);
  qrecover::EpisodeSettings episode;
  const qrecover::TrainerParams tp = qrecover::trainer_params(config, episode, 1);
  const double learned = qrecover::with_trainer(config, tp, [&](auto& trainer) {
    qrecover::SessionParams session;
    session.episodes = 2;
    qrecover::run_session(trainer, robot, robot.path(), session);
    qrecover::io::save_learner(file, config, trainer);
    return trainer.trim().rate_rad_s();
  });
  REQUIRE(learned != 0.0);
  const double restored = qrecover::with_trainer(config, tp, [&](auto& trainer) {
    REQUIRE(qrecover::io::load_learner(file, config, trainer));
    return trainer.trim().rate_rad_s();
  });
  CHECK(restored == learned);  // the shortest round-trip form: exact
  std::filesystem::remove(file);
}
