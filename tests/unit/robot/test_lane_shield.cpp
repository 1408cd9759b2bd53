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
#include <optional>
#include <random>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using qrecover::deg_to_rad;
using qrecover::LaneParams;
using qrecover::LaneShield;
using qrecover::NominalBase;
using qrecover::PositionEstimate;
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

/// A base told `latency_s`, without limits.
NominalBase told_base(double latency_s = 0.0) {
  return {qrecover::LatencySplit::of(latency_s, period), period, qrecover::AccelerationLimits{}};
}

/// A shield on a base told no latency, without limits.
LaneShield shield_of(const LaneParams& lane) {
  return {lane, qrecover::CombinedAngle{}, told_base(), 1};
}

/// What a shield's check needs besides the pose: nothing in flight, the seed's actions untrimmed.
struct CheckInputs {
  qrecover::CommandHistory<3> sent;
  qrecover::SeedActionSet actions = qrecover::seed_actions();
  qrecover::CommandTrim trim;

  /// `feed_forward_curvature`: what the trainer's own prediction feeds the command forward with.
  qrecover::ShieldDecision check(const LaneShield& shield, const qrecover::Pose2D& pose,
                                 std::size_t chosen, double feed_forward_curvature = 0.0) const {
    qrecover::Observation at;
    at.pose = pose;
    at.feed_forward_curvature = feed_forward_curvature;
    return shield.check(at, line, sent, actions, trim, chosen);
  }
};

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
  CHECK(d.turn_rad_s() == Approx(commanded));  // where it was measured
  // Worth keeping with a table once it averages a full window, as recall() weighs it.
  CHECK_FALSE(d.measured().has_value());
  for (std::size_t k = 3; k < TurnDamageEstimate::averaged_samples; ++k) {
    yaw += (commanded + damage) * period;
    d.observe(yaw, commanded * period, period, /*moved=*/true);
  }
  REQUIRE(d.measured().has_value());
  CHECK(d.measured()->rate_rad_s == Approx(damage));
}

TEST_CASE("the damage estimate's standard error comes from how its samples scatter") {
  TurnDamageEstimate d;
  d.restart(0.0);
  double yaw = 0.0;
  const double scatter = deg_to_rad(3.0);
  for (int k = 0; k < 400; ++k) {  // a damage of 10 deg/s, +-3 deg/s by turns
    yaw += (deg_to_rad(10.0) + (k % 2 == 0 ? scatter : -scatter)) * period;
    d.observe(yaw, 0.0, period, /*moved=*/true);
  }
  CHECK(d.rate_rad_s() == Approx(deg_to_rad(10.0)).margin(scatter / 2.0));
  // Alternating samples about a 5-sample mean deviate by a little more than the scatter.
  CHECK(d.spread_rad_s() == Approx(scatter).epsilon(0.25));
  CHECK(d.standard_error_rad_s() == Approx(d.spread_rad_s() / std::sqrt(5.0)));

  TurnDamageEstimate steady;  // no scatter: nothing added to the prediction's uncertainty
  steady.restart(0.0);
  for (int k = 1; k <= 20; ++k) {
    steady.observe(deg_to_rad(10.0) * period * k, 0.0, period, /*moved=*/true);
  }
  CHECK(steady.standard_error_rad_s() == Approx(0.0).margin(1e-12));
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

TEST_CASE("the position estimate smooths white pose noise as its gain says, and no more") {
  // A robot driving a circle (0.2 m/s, 10 deg/s); its reported x and y carry white noise.
  const double noise_m = 0.005;
  const double v = 0.2;
  const double w = deg_to_rad(10.0);
  for (const double gain : {0.2, 0.5}) {
    PositionEstimate e;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, noise_m);
    qrecover::Pose2D truth{};
    double sum_sq = 0.0;
    std::size_t n = 0;
    for (int k = 0; k < 5000; ++k) {
      const qrecover::Pose2D reported{truth.x + noise(rng), truth.y + noise(rng), truth.yaw};
      e.observe(reported, k == 0 ? 0.0 : v * period, gain);
      if (k >= 100) {  // past the first estimate's transient
        const qrecover::Pose2D est = e.of({});
        sum_sq += (est.x - truth.x) * (est.x - truth.x) + (est.y - truth.y) * (est.y - truth.y);
        ++n;
      }
      qrecover::integrate_arc(truth, v, w, period);
    }
    // Per axis, a first-order filter leaves noise * sqrt(gain / (2 - gain)); the chord of a
    // 2 degree arc is shorter than the arc by 0.005 %, far below the noise.
    const double rms_per_axis = std::sqrt(sum_sq / (2.0 * static_cast<double>(n)));
    INFO("gain " << gain << ": rms " << rms_per_axis);
    CHECK(rms_per_axis == Approx(noise_m * std::sqrt(gain / (2.0 - gain))).epsilon(0.1));
  }
}

TEST_CASE("the position estimate at gain 1 is the reported pose, and restarts after a gap") {
  PositionEstimate e;
  const qrecover::Pose2D a{1.0, 2.0, 0.3};
  CHECK(e.of(a).x == 1.0);  // no estimate yet: the reported pose
  e.observe(a, 0.0, 1.0);
  const qrecover::Pose2D b{1.5, 2.5, 0.4};
  e.observe(b, 0.3, 1.0);
  CHECK(e.of({}).x == 1.5);
  CHECK(e.of({}).y == 2.5);
  e.observe({1.6, 2.6, 0.4}, 0.0, 0.5);  // at rest: halfway from the estimate to the report
  CHECK(e.of({}).x == Approx(1.55));
  e.restart();
  const qrecover::Pose2D c{9.0, 9.0, 0.0};
  e.observe(c, 5.0, 0.2);  // after a gap the motion is not used: a new series
  CHECK(e.of({}).x == 9.0);
}

TEST_CASE("a report far from the prediction restarts the estimate: the model was wrong") {
  // The model says the robot drives 4 cm a period; something holds it still.
  PositionEstimate e;
  const qrecover::Pose2D still{1.0, 0.0, 0.0};
  e.observe(still, 0.0, 0.2, 0.03);
  e.observe(still, 0.04, 0.2, 0.03);  // 4 cm off the prediction: taken as reported
  CHECK(e.of({}).x == 1.0);
  CHECK(e.resets() == 1);
  e.observe(still, 0.02, 0.2, 0.03);  // 2 cm: blended, 0.8 of the prediction
  CHECK(e.of({}).x == Approx(1.016));
  CHECK(e.resets() == 1);
}

namespace {

/// A latency fit told `told_s` on a robot (0.2 m/s, -10 deg/s turn damage) whose commands act
/// `actual_periods` late, after `periods` periods of commands that change every period unless
/// `steady`.
qrecover::LatencyFit fitted(double told_s, std::size_t actual_periods, bool steady = false) {
  qrecover::LatencyFit fit(told_base(told_s), 7, deg_to_rad(30.0));
  qrecover::CommandHistory<9> sent;
  const double damage = deg_to_rad(-10.0);
  fit.restart(0.0);
  double yaw = 0.0;
  for (int k = 0; k < 20; ++k) {
    sent.push({0.2, steady || k % 3 == 0 ? 0.5 : -0.3});
    const qrecover::VelocityCommand& acting = sent.ago(actual_periods);
    yaw += acting.linear > 0.0 ? (acting.angular + damage) * period : 0.0;
    fit.advance(sent);
    fit.observe(yaw);
  }
  return fit;
}

}  // namespace

TEST_CASE("the latency fit finds the latency the yaw changes follow when told one period wrong") {
  const qrecover::LatencyFit late = fitted(0.2, 0);  // told 0.2 s, acts at once
  CHECK(late.latency_s() == Approx(0.0).margin(1e-12));
  CHECK_FALSE(late.told());
  CHECK(late.switches() == 1);
  CHECK(late.damage().rate_rad_s() == Approx(deg_to_rad(-10.0)));
  CHECK(late.base().latency().periods == 0);

  const qrecover::LatencyFit early = fitted(0.0, 1);  // told none, acts a period late
  CHECK(early.latency_s() == Approx(0.2));
  CHECK(early.damage().rate_rad_s() == Approx(deg_to_rad(-10.0)));

  const qrecover::LatencyFit right = fitted(0.2, 1);  // told right: kept
  CHECK(right.told());
  CHECK(right.switches() == 0);
  CHECK(right.damage().rate_rad_s() == Approx(deg_to_rad(-10.0)));

  // Commands that never change tell no latency from another: the told one is kept.
  const qrecover::LatencyFit steady = fitted(0.2, 0, /*steady=*/true);
  CHECK(steady.told());
  CHECK(steady.damage().rate_rad_s() == Approx(deg_to_rad(-10.0)));

  // forget() goes back to the told latency.
  qrecover::LatencyFit again = late;
  again.forget();
  CHECK(again.told());
  CHECK(again.damage().samples() == 0);
}

TEST_CASE("best's lane fits the latency of a robot that acts at once when told a period") {
  qrecover::presets::BestTrainer trainer =
      qrecover::presets::best_trainer(qrecover::presets::best(/*latency_s=*/period), 1);
  CHECK(trainer.lane().latency().told());
  qrecover::LatencyFitReport report;
  CHECK(!report.after_episode(trainer.lane().latency()));  // the told latency: nothing to say
  qrecover_test::ToyRobot robot(qrecover_test::ToyRobotParams{period, deg_to_rad(-10.0), {}});
  const qrecover::EpisodeRecord r = trainer.run_episode(robot, line, qrecover::EpisodeMode::train);
  CHECK(trainer.lane().latency().latency_s() == Approx(0.0).margin(1e-12));
  CHECK(trainer.lane().latency().switches() >= 1);
  CHECK(trainer.lane().damage().rate_rad_s() == Approx(deg_to_rad(-10.0)).margin(1e-6));
  CHECK(r.summary.max_abs_cross_track_m <= 0.05);

  // The log hears of the change once, with both latencies, and of the way back.
  const std::optional<std::string> moved = report.after_episode(trainer.lane().latency());
  REQUIRE(moved);
  CHECK(moved->find("a latency of 0.000 s, not the 0.200 s it was told") != std::string::npos);
  CHECK(!report.after_episode(trainer.lane().latency()));
  qrecover::LatencyFit forgotten = trainer.lane().latency();
  forgotten.forget();
  const std::optional<std::string> back = report.after_episode(forgotten);
  REQUIRE(back);
  CHECK(*back == "the lane is back on the told latency of 0.200 s");
}

TEST_CASE("the shield decides from the estimated position, not from a noisy report") {
  LaneParams lane;
  lane.half_width_m = 0.05;
  LaneShield shield = shield_of(lane);
  const CheckInputs in;
  const std::size_t hard_right = 0;
  // Driving along the line 1 cm right of it at 0.2 m/s, then one report 3 cm further right (a
  // noise spike).
  shield.start({0.0, -0.01, 0.0});
  qrecover::CommandHistory<3> sent;
  const auto drive_to = [&](const qrecover::Pose2D& pose) {
    sent.push({0.2, 0.0});
    shield.advance(sent);
    shield.observe(pose);
  };
  for (int k = 1; k <= 20; ++k) {
    drive_to({0.04 * k, -0.01, 0.0});
  }
  const qrecover::Pose2D spike{0.84, -0.04, 0.0};
  drive_to(spike);
  CHECK(shield.position().of(spike).y == Approx(-0.016));  // 0.2 of the spike
  CHECK_FALSE(in.check(shield, spike, hard_right).overridden);
  // The same report taken as it is (gain 1) would have been refused.
  lane.position_gain = 1.0;
  LaneShield raw = shield_of(lane);
  raw.start(spike);
  CHECK(in.check(raw, spike, hard_right).overridden);
}

TEST_CASE("the shield lets a command through that can recover, and replaces one that cannot") {
  LaneParams lane;
  lane.half_width_m = 0.05;
  const LaneShield shield = shield_of(lane);
  const CheckInputs in;
  // 3.5 cm right of the line, heading 20 degrees further right.
  const qrecover::Pose2D pose{0.0, -0.035, deg_to_rad(-20.0)};
  const std::size_t hard_right = 0;  // -50 deg/s
  const std::size_t hard_left = in.actions.size() - 1;

  const qrecover::ShieldDecision back = in.check(shield, pose, hard_left);
  CHECK_FALSE(back.overridden);
  CHECK(back.action == hard_left);

  const qrecover::ShieldDecision away = in.check(shield, pose, hard_right);
  CHECK(away.overridden);
  CHECK(in.actions[away.action].angular > 0.0);  // it turns back toward the line

  // Far from the edge nothing is replaced.
  const qrecover::Pose2D centre{0.0, 0.0, 0.0};
  CHECK_FALSE(in.check(shield, centre, hard_right).overridden);
}

TEST_CASE("the shield judges a command with the feed-forward the trainer sends it with") {
  // At an arc's end the trainer's prediction may still lie on the arc while the lane's own start
  // pose lies past it: the command carries the arc's feed-forward all the same.
  LaneParams lane;
  lane.half_width_m = 0.05;
  const LaneShield shield = shield_of(lane);
  const CheckInputs in;
  const qrecover::Pose2D centre{0.0, 0.0, 0.0};
  const std::size_t hard_left = in.actions.size() - 1;
  CHECK_FALSE(in.check(shield, centre, hard_left).overridden);
  // Fed forward for an arc of radius 0.1 m turning left (+2 rad/s at 0.2 m/s) on top of
  // +50 deg/s, the robot turns 33 degrees off in a period and cannot recover within the lane.
  const qrecover::ShieldDecision on_arc = in.check(shield, centre, hard_left, 10.0);
  CHECK(on_arc.overridden);
  CHECK(in.actions[on_arc.action].angular < in.actions[hard_left].angular);
}

TEST_CASE("the shield follows a recovery that crosses the path at an angle past the crossing") {
  // 8.5 cm left of the line in a 10 cm lane, heading 45 degrees toward it, nothing measured yet
  // (the damage may be 30 deg/s either way): the robot comes nearer the line for periods on
  // end, then crosses it too steeply to turn parallel before the far edge. The prediction used
  // to stop once it came nearer two periods in a row and let the straight-on command through.
  LaneParams lane;
  lane.half_width_m = 0.1;
  const LaneShield shield = shield_of(lane);
  const CheckInputs in;
  const qrecover::Pose2D steep{0.0, 0.085, deg_to_rad(-45.0)};
  const std::size_t straight_on = in.actions.neutral();
  const qrecover::ShieldDecision d = in.check(shield, steep, straight_on);
  CHECK(d.overridden);
  CHECK(in.actions[d.action].angular > 0.0);  // it turns parallel sooner
  // Heading along the line there is nothing to overshoot.
  const qrecover::Pose2D along{0.0, 0.085, deg_to_rad(-5.0)};
  CHECK_FALSE(in.check(shield, along, straight_on).overridden);
}

TEST_CASE("the shield allows for a damage that changes with the turn rate commanded") {
  // 2.25 cm left of the line in a 5 cm lane on a base 0.2 s late, after 12 s of driving along it
  // told -30 deg/s against a damage of +30 deg/s. A weaker motor takes a share of every turn:
  // the recovery from a period at +25 deg/s must turn right, 80 deg/s away from where the damage
  // was measured, and may turn 4 deg/s less than it would at that damage.
  const double y = 0.0225;
  const auto decisions = [y](double share) {
    LaneParams lane;
    lane.half_width_m = 0.05;
    lane.turn_share_uncertainty = share;
    LaneShield shield(lane, qrecover::CombinedAngle{}, told_base(0.2), 2);
    CheckInputs in;
    shield.start({0.0, y, 0.0});
    for (int k = 1; k <= 60; ++k) {
      in.sent.push({0.2, deg_to_rad(-30.0)});
      shield.advance(in.sent);
      shield.observe({0.04 * k, y, 0.0});
    }
    CHECK(shield.damage().rate_rad_s() == Approx(deg_to_rad(30.0)));
    CHECK(shield.damage().turn_rad_s() == Approx(deg_to_rad(-30.0)));
    std::vector<bool> refused;
    for (std::size_t a = 0; a < in.actions.size(); ++a) {
      refused.push_back(in.check(shield, {2.4, y, 0.0}, a).overridden);
    }
    return refused;
  };
  const std::vector<bool> constant = decisions(0.0);
  const std::vector<bool> shared = decisions(0.05);
  const std::size_t left_25 = 7;  // +25 deg/s
  CHECK_FALSE(constant[left_25]);
  CHECK(shared[left_25]);
  for (std::size_t a = 0; a < constant.size(); ++a) {
    CHECK((!constant[a] || shared[a]));  // it lets through nothing the constant damage refuses
  }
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
  const LaneShield shield(lane, angle, told_base(), 1);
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
  p.horizon_s = 1.0;
  p.damage_error_sigmas = -1.0;
  CHECK_THAT(message(p), Contains("LaneParams.damage_error_sigmas = -1"));
  p.damage_error_sigmas = 2.0;
  for (const double share : {-0.1, 1.5, std::nan("")}) {
    p.turn_share_uncertainty = share;
    CHECK_THAT(message(p), Contains("LaneParams.turn_share_uncertainty"));
  }
  p.turn_share_uncertainty = 0.05;
  for (const double gain : {0.0, 1.5, std::nan("")}) {
    p.position_gain = gain;
    CHECK_THAT(message(p), Contains("LaneParams.position_gain"));
  }
  p.position_gain = 0.2;
  p.position_reset_m = 0.0;
  CHECK_THAT(message(p), Contains("LaneParams.position_reset_m = 0"));
}

TEST_CASE("the shield's recovery mixes two actions when the damage lies between them") {
  // A damage of -25 deg/s, measured exactly: +25 deg/s holds the heading, and the turn back
  // wanted lies between it and +50. 2.5 cm right of the line heading 1 degree away, in a lane
  // that allows 3 cm: a recovery that sends the nearest action alone holds +25 while the combined
  // angle is under 5 degrees, drifting out to 3.5 cm; one that mixes +25 and +50 turns back at
  // the rate wanted on average and stays within the lane.
  LaneParams lane;
  lane.half_width_m = 0.05;
  lane.margin_m = 0.02;
  lane.damage_uncertainty_rad_s = 0.0;
  lane.turn_share_uncertainty = 0.0;
  LaneShield shield = shield_of(lane);
  CheckInputs in;
  const double y = -0.025;
  shield.start({0.0, y, 0.0});
  for (int k = 1; k <= 60; ++k) {
    in.sent.push({0.2, deg_to_rad(25.0)});
    shield.advance(in.sent);
    shield.observe({0.04 * k, y, 0.0});
  }
  REQUIRE(shield.damage().rate_rad_s() == Approx(deg_to_rad(-25.0)));
  const std::size_t left_25 = 7;  // +25 deg/s: no turn with the damage
  CHECK_FALSE(in.check(shield, {2.4, y, deg_to_rad(-1.0)}, left_25).overridden);
  const std::size_t hard_right = 0;  // -75 deg/s with the damage: the lane still binds
  CHECK(in.check(shield, {2.4, y, deg_to_rad(-1.0)}, hard_right).overridden);
}
