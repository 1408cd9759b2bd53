#include <qrecover/config/presets.hpp>
#include <qrecover/config/seed_trainers.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/robot/lane_shield.hpp>
#include <qrecover/training/trainer.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/errors.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

using Catch::Matchers::Contains;
using qrecover::deg_to_rad;
using qrecover::LaneParams;
using qrecover::LaneShield;
using qrecover::NominalBase;
using qrecover::TurnDamageEstimate;

namespace {

const qrecover::StraightLine line({0.0, 0.0}, 0.0);
constexpr double period = 0.2;

std::string message(const LaneParams& p) {
  return qrecover_test::message_of<qrecover::InvalidParameter>([&] { p.validate(); });
}

/// The largest |cross-track| of `episodes` training episodes of the seed's optimised learner on
/// a robot with a -13 deg/s turn bias, in a lane of `half_width_m` (0: none).
double training_reach(double half_width_m, std::uint64_t seed, std::size_t episodes) {
  qrecover::TrainerParams p = qrecover::trainer_params(qrecover::presets::optimized(), {}, seed);
  p.lane.half_width_m = half_width_m;
  qrecover::presets::OptimizedTrainer trainer(p, qrecover::seed_actions());
  qrecover_test::ToyRobot robot(qrecover_test::ToyRobotParams{period, deg_to_rad(-13.0), {}});
  double reach = 0.0;
  for (std::size_t e = 0; e < episodes; ++e) {
    const qrecover::EpisodeRecord r =
        trainer.run_episode(robot, line, qrecover::EpisodeMode::train);
    reach = std::max(reach, r.summary.max_abs_cross_track_m);
  }
  return reach;
}

/// best (told no latency: the toy robot acts at once) in a 5 cm lane on a robot with a
/// `bias_deg_s` turn bias: the steps the lane replaced over `episodes` training episodes.
std::size_t steps_replaced(bool learn_refusals, double bias_deg_s, std::uint64_t seed,
                           std::size_t episodes) {
  qrecover::LearnerConfig c = qrecover::presets::best();
  c.predict_state = false;
  c.delay_reward = false;
  c.lane.learn_refusals = learn_refusals;
  qrecover::presets::BestTrainer trainer = qrecover::presets::best_trainer(c, seed);
  qrecover_test::ToyRobot robot(qrecover_test::ToyRobotParams{period, deg_to_rad(bias_deg_s), {}});
  std::size_t replaced = 0;
  for (std::size_t e = 0; e < episodes; ++e) {
    replaced +=
        trainer.run_episode(robot, line, qrecover::EpisodeMode::train).summary.shielded_steps;
  }
  return replaced;
}

}  // namespace

TEST_CASE("the damage estimate measures a constant turn-rate damage from the first period") {
  TurnDamageEstimate d;
  const double damage = deg_to_rad(-13.0);
  const double commanded = deg_to_rad(25.0);
  d.restart(0.0);
  double yaw = 0.0;
  for (int k = 0; k < 3; ++k) {
    yaw += (commanded + damage) * period;
    d.observe(yaw, commanded * period, period, /*moved=*/true);
    CHECK(d.rate_rad_s() == Approx(damage));
  }
  CHECK(d.samples() == 3);
}

TEST_CASE("a period at rest or after a gap gives no sample") {
  TurnDamageEstimate d;
  d.restart(0.0);
  d.observe(0.5, 0.0, period, /*moved=*/false);  // a base at rest turned: not the damage
  CHECK(d.samples() == 0);
  d.break_series();
  d.observe(1.0, 0.0, period, /*moved=*/true);  // starts a new series only
  CHECK(d.samples() == 0);
  d.observe(1.0 + deg_to_rad(5.0) * period, 0.0, period, /*moved=*/true);
  CHECK(d.samples() == 1);
  CHECK(d.rate_rad_s() == Approx(deg_to_rad(5.0)));
}

TEST_CASE("the shield lets a command through that can recover, and replaces one that cannot") {
  LaneParams lane;
  lane.half_width_m = 0.05;
  LaneShield shield(lane, qrecover::CombinedAngle{});
  const NominalBase base(qrecover::LatencySplit{}, period, qrecover::AccelerationLimits{});
  const qrecover::CommandHistory<3> sent;
  const qrecover::SeedActionSet actions = qrecover::seed_actions();
  const qrecover::CommandTrim trim;
  // 3.5 cm right of the line, heading 20 degrees further right.
  const qrecover::Pose2D pose{0.0, -0.035, deg_to_rad(-20.0)};
  const std::size_t hard_right = 0;  // -50 deg/s
  const std::size_t hard_left = actions.size() - 1;

  const qrecover::ShieldDecision back =
      shield.check(pose, line, base, sent, actions, trim, hard_left);
  CHECK_FALSE(back.overridden);
  CHECK(back.action == hard_left);

  const qrecover::ShieldDecision away =
      shield.check(pose, line, base, sent, actions, trim, hard_right);
  CHECK(away.overridden);
  CHECK(actions[away.action].angular > 0.0);  // it turns back toward the line

  // Far from the edge nothing is replaced.
  const qrecover::Pose2D centre{0.0, 0.0, 0.0};
  CHECK_FALSE(shield.check(centre, line, base, sent, actions, trim, hard_right).overridden);
}

TEST_CASE("with a lane the learner explores without leaving it; without one it leaves it") {
  double with_lane = 0.0;
  double without = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    with_lane = std::max(with_lane, training_reach(0.05, seed, 3));
    without = std::max(without, training_reach(0.0, seed, 3));
  }
  CHECK(with_lane <= 0.05);
  CHECK(without > 0.10);
}

TEST_CASE("leaving the lane looks like the robot on its edge, heading square out of it") {
  LaneParams lane;
  lane.half_width_m = 0.05;
  const qrecover::CombinedAngle angle{};
  const LaneShield shield(lane, angle);
  qrecover::Observation at;
  at.error.cross_track = -0.02;  // right of the line: it would leave on the right
  at.error.heading_error = deg_to_rad(3.0);
  at.error.path_heading = deg_to_rad(10.0);
  const qrecover::Observation out = shield.leaving(at, 7);
  CHECK(out.error.cross_track == -0.05);
  CHECK(out.error.heading_error == Approx(-0.5 * qrecover::pi));
  CHECK(out.pose.yaw == Approx(deg_to_rad(10.0 - 90.0)));
  CHECK(out.combined_angle == Approx(angle(out.error)));
  CHECK(out.combined_angle > deg_to_rad(20.0));  // past every bin edge of the seed's
  CHECK(out.previous_action == 7);
}

TEST_CASE("learning the refused actions stops the explorer asking for them again") {
  // best tries every action once in every state (the count bonus); a refused action is
  // not sent, so unless it is learnt as refused it stays untried and is asked for again.
  for (const double bias : {-20.0, 13.0}) {
    std::size_t learnt = 0;
    std::size_t not_learnt = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      learnt += steps_replaced(true, bias, seed, 3);
      not_learnt += steps_replaced(false, bias, seed, 3);
    }
    INFO("bias " << bias << ": replaced " << learnt << " steps learnt, " << not_learnt << " not");
    CHECK(2 * learnt < not_learnt);
  }
}

TEST_CASE("an evaluation the lane helped in its pass window does not pass") {
  const qrecover::PassCriterion pass{3.0, 0.05};
  qrecover::CrossTrackStats stats;
  qrecover::EpisodeSummary s;
  s.end = qrecover::EpisodeEnd::terminated;
  stats.reset(pass, 4.0);
  stats.add(0.01, 0.5, /*shielded=*/true);  // before the window: the approach
  stats.add(0.01, 2.0);
  stats.write(s);
  CHECK(s.passed);
  stats.add(0.01, 3.0, /*shielded=*/true);
  stats.write(s);
  CHECK(s.window_shielded_steps == 1);
  CHECK_FALSE(s.passed);
}

TEST_CASE("LaneParams refuses what it cannot keep, naming the field and value") {
  LaneParams p;
  CHECK_NOTHROW(p.validate());  // no lane
  p.half_width_m = -0.1;
  CHECK_THAT(message(p), Contains("LaneParams.half_width_m = -0.1"));
  p.half_width_m = 0.01;
  p.margin_m = 0.01;
  CHECK_THAT(message(p), Contains("LaneParams.margin_m = 0.01"));
  p.margin_m = 0.0;
  p.horizon_s = 0.0;
  CHECK_THAT(message(p), Contains("LaneParams.horizon_s = 0"));
}
