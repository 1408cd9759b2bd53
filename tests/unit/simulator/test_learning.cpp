// End to end: the seed's optimised trainer learns to drive straight on the simulated,
// biased Magni.
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/training/session.hpp>
#include <qrecover_sim/sim.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

using qrecover::deg_to_rad;
using qrecover::sim::SimParams;
using qrecover::sim::SimRobot;

namespace {

struct Outcome {
  std::optional<std::size_t> episodes_to_learn;
  double last_eval_true_final_abs_cross_track = 0.0;
};

template <class TrainerT>
Outcome learn(TrainerT trainer, const SimParams& params) {
  SimRobot robot(params);
  const qrecover::StraightLine path = robot.path();
  qrecover::SessionParams session;
  session.episodes = 30;
  session.eval_every = 2;
  session.stop_after_passes = 1;
  Outcome out;
  const auto on_episode = [&](const qrecover::SessionEvent& event) {
    if (event.record.summary.mode != qrecover::EpisodeMode::evaluate) {
      return;
    }
    // The truth at the end of the evaluation, not what the odometry says.
    out.last_eval_true_final_abs_cross_track =
        std::fabs(path.project(robot.true_pose()).cross_track);
  };
  out.episodes_to_learn =
      qrecover::run_session(trainer, robot, path, session, on_episode).episodes_to_learn;
  return out;
}

}  // namespace

TEST_CASE("the optimised trainer learns against SimRobot with bias -10 deg/s within 30 episodes") {
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(-10.0);
  for (std::uint64_t seed : {1U, 2U, 3U, 4U, 5U}) {
    CAPTURE(seed);
    p.seed = seed;
    const Outcome out = learn(qrecover::presets::optimized_trainer(seed), p);
    REQUIRE(out.episodes_to_learn.has_value());
    CHECK(*out.episodes_to_learn <= 30);
    CHECK(out.last_eval_true_final_abs_cross_track < 0.05);
  }
}

TEST_CASE("over 200 seeds the optimised trainer learns as fast as the reference implementation") {
  // reference-numbers.md: optimised, bias -10 deg/s: mean 2.9 training episodes, 100 % learn.
  // Wide bounds: this checks the simulator is the same problem, not a tuned number.
  SimParams p;
  p.damage.bias_rad_s = deg_to_rad(-10.0);
  std::size_t learned = 0;
  double sum = 0.0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    p.seed = seed;
    const Outcome out = learn(qrecover::presets::optimized_trainer(seed), p);
    if (out.episodes_to_learn) {
      ++learned;
      sum += static_cast<double>(*out.episodes_to_learn);
    }
  }
  CHECK(learned >= 198);
  const double mean = sum / static_cast<double>(learned);
  CHECK(mean > 2.0);
  CHECK(mean < 4.0);
}

TEST_CASE("with a flat tyre the learner straightens the odometry while the truth curves away") {
  SimParams p;
  p.damage.wheel_radius_scale = 0.97;  // the encoders cannot see it
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    CAPTURE(seed);
    p.seed = seed;
    const Outcome out = learn(qrecover::presets::optimized_trainer(seed), p);
    // The odometry looks undamaged, so the evaluation passes...
    REQUIRE(out.episodes_to_learn.has_value());
    // ...while the real robot ended far right of the path (about 0.7 m after 4 m).
    CHECK(out.last_eval_true_final_abs_cross_track > 0.3);
  }
}
