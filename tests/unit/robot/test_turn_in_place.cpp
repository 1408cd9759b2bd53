// The turn on the spot closes under bias, motor ratio and latency, where the proportional rule
// it replaces stops short.
#include <qrecover/robot/turn_in_place.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

using qrecover::CommandHistory;
using qrecover::deg_to_rad;
using qrecover::LatencySplit;
using qrecover::pi;
using qrecover::stop_command;
using qrecover::TurnInPlace;
using qrecover::TurnInPlaceParams;
using qrecover::TurnStatus;
using qrecover::VelocityCommand;
using qrecover::wrap_angle;

namespace {

/// A heading only: turn rate = ratio x commanded + bias, commands acting `latency` late, a
/// stop command leaving it still (as the simulator and the fake Magni do).
class TinyTurner {
public:
  TinyTurner(double bias_rad_s, double ratio, double latency_s, double period_s)
      : bias_(bias_rad_s),
        ratio_(ratio),
        period_(period_s),
        split_(LatencySplit::of(latency_s, period_s)) {}

  double yaw() const noexcept { return yaw_; }

  void tick(const VelocityCommand& sent) noexcept {
    sent_.push(sent);
    if (split_.fraction_s > 0.0) {
      drive(sent_.ago(split_.periods + 1), split_.fraction_s);
    }
    drive(sent_.ago(split_.periods), period_ - split_.fraction_s);
  }

private:
  void drive(const VelocityCommand& c, double dt) noexcept {
    if (c != stop_command) {
      yaw_ = wrap_angle(yaw_ + (ratio_ * c.angular + bias_) * dt);
    }
  }

  double bias_;
  double ratio_;
  double period_;
  LatencySplit split_;
  CommandHistory<16> sent_;
  double yaw_ = 0.0;
};

struct Outcome {
  TurnStatus status = TurnStatus::turning;
  double final_error = 0.0;  ///< after every command in flight has acted
  double worst_overshoot = 0.0;
  std::size_t steps = 0;
};

/// Runs `next(yaw) -> command` until it returns stop, then lets the commands in flight act.
template <class Next>
Outcome run_turn(TinyTurner& robot, double target, std::size_t max_steps, Next next) {
  Outcome o;
  const double start_error = wrap_angle(target - robot.yaw());
  for (; o.steps < max_steps; ++o.steps) {
    const VelocityCommand c = next(robot.yaw());
    robot.tick(c);
    const double e = wrap_angle(target - robot.yaw());
    if (e * start_error < 0.0) {
      o.worst_overshoot = std::max(o.worst_overshoot, std::fabs(e));
    }
    if (c == stop_command) {
      break;
    }
  }
  for (int i = 0; i < 4; ++i) {
    robot.tick(stop_command);
  }
  o.final_error = wrap_angle(target - robot.yaw());
  return o;
}

/// The ROS node's old rule: at least 0.1 rad/s, twice the error, at most 0.6 rad/s.
VelocityCommand old_proportional(double yaw, double target) {
  const double error = wrap_angle(target - yaw);
  if (std::fabs(error) < 0.05) {
    return stop_command;
  }
  const double rate = std::min(0.6, 2.0 * std::fabs(error));
  return {0.0, std::copysign(std::max(rate, 0.1), error)};
}

}  // namespace

TEST_CASE("turn in place: arrives within tolerance under bias, motor ratio and latency") {
  TurnInPlaceParams p;
  p.timeout_s = 60.0;
  const std::size_t cap = 1000;
  std::size_t turns = 0;
  for (const double bias_deg : {-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0}) {
    for (const double ratio : {0.8, 0.9, 1.0}) {
      for (const double latency : {0.0, 0.05, 0.1, 0.2}) {
        p.latency_s = latency;
        TurnInPlace<> turn(p);
        TinyTurner robot(deg_to_rad(bias_deg), ratio, latency, p.period_s);
        // Two shuttle turns each way, the second with the correction learnt by the first.
        for (const double target : {pi - 0.02, 0.01, -pi + 0.03, 0.0, 1.0}) {
          turn.begin(target);
          const Outcome o =
              run_turn(robot, target, cap, [&](double yaw) { return turn.step(yaw); });
          INFO("bias " << bias_deg << " deg/s, ratio " << ratio << ", latency " << latency
                       << " s, target " << target << ": " << qrecover::to_string(turn.status())
                       << " after " << o.steps << " steps, error " << o.final_error);
          REQUIRE(turn.status() == TurnStatus::arrived);
          CHECK(std::fabs(o.final_error) <= p.tolerance_rad);
          CHECK(o.worst_overshoot <= p.tolerance_rad);
          CHECK(turn.step(robot.yaw()) == stop_command);  // stays stopped
          ++turns;
        }
      }
    }
  }
  CHECK(turns == 9 * 3 * 4 * 5);
}

TEST_CASE("turn in place: the proportional rule it replaces stops 5 degrees short at -10 deg/s") {
  TinyTurner robot(deg_to_rad(-10.0), 1.0, 0.0, 0.2);
  const double target = pi - 0.02;                  // turning counter-clockwise, against the bias
  const Outcome old = run_turn(robot, target, 150,  // 30 s at 0.2 s
                               [&](double yaw) { return old_proportional(yaw, target); });
  CHECK(old.steps == 150);  // the node's timeout
  CHECK(std::fabs(old.final_error) > deg_to_rad(4.0));
  CHECK(std::fabs(old.final_error) < deg_to_rad(6.0));

  TinyTurner same(deg_to_rad(-10.0), 1.0, 0.0, 0.2);
  TurnInPlace<> turn(TurnInPlaceParams{});
  turn.begin(target);
  const Outcome ours = run_turn(same, target, 150, [&](double yaw) { return turn.step(yaw); });
  CHECK(turn.status() == TurnStatus::arrived);
  CHECK(ours.steps < 50);
  CHECK(std::fabs(ours.final_error) <= 0.05);
}

TEST_CASE("turn in place: gives up at the timeout with zero velocity") {
  TurnInPlaceParams p;
  p.timeout_s = 2.0;
  TurnInPlace<> turn(p);
  turn.begin(pi / 2);
  std::size_t steps = 0;
  VelocityCommand c{};
  do {
    c = turn.step(0.0);  // a robot that never turns
    ++steps;
  } while (c != stop_command && steps < 100);
  CHECK(turn.status() == TurnStatus::timed_out);
  CHECK(steps == 11);  // 10 periods of 0.2 s, then the stop
  CHECK(turn.correction_rad_s() == Approx(-p.max_correction_rad_s));  // bounded
}

TEST_CASE("turn in place: bad parameters name the field and the value") {
  const auto message = [](TurnInPlaceParams p) {
    try {
      TurnInPlace<> t(p);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TurnInPlaceParams p;
  p.tolerance_rad = 0.0;
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.tolerance_rad = 0"));
  p = {};
  p.correction_gain = 1.5;
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.correction_gain = 1.5"));
  p = {};
  p.latency_s = 100.0;
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.latency_s = 100"));
  CHECK_THAT(message(p), Catch::Contains("at most 30 control periods"));
}
