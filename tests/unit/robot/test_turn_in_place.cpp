// The turn on the spot closes under bias, motor ratio and latency, where the proportional rule
// it replaces stops short.
#include <qrecover/geometry/arc.hpp>
#include <qrecover/geometry/path.hpp>
#include <qrecover/robot/turn_in_place.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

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

/// A Magni-sized base (0.33 m between the wheels) whose right motor gives `ratio` of what it is
/// told, commands acting `latency` late: turning on the spot it also moves along its heading.
class UnequalMotors {
public:
  UnequalMotors(double ratio, double latency_s, double period_s, const qrecover::Pose2D& start = {})
      : ratio_(ratio),
        period_(period_s),
        split_(LatencySplit::of(latency_s, period_s)),
        pose_(start) {}

  const qrecover::Pose2D& pose() const noexcept { return pose_; }

  void tick(const VelocityCommand& sent) noexcept {
    sent_.push(sent);
    const VelocityCommand& c = sent_.ago(split_.periods);
    const double right = ratio_ * (c.linear + 0.5 * track_m * c.angular);
    const double left = c.linear - 0.5 * track_m * c.angular;
    qrecover::integrate_arc(pose_, 0.5 * (right + left), (right - left) / track_m, period_);
  }

private:
  static constexpr double track_m = 0.33;
  double ratio_;
  double period_;
  LatencySplit split_;
  CommandHistory<16> sent_;
  qrecover::Pose2D pose_{};
};

/// How far sideways (across its heading before the turn) the robot moves over a half turn begun
/// while it still drives at 0.2 m/s, from where the forward commands in flight leave it; and the
/// turn's end status.
template <class Begin, class Step>
std::pair<double, TurnStatus> sideways_in_half_turn(Begin begin, Step step, TurnInPlace<>& turn) {
  UnequalMotors robot(0.9, 0.2, 0.1);
  for (int k = 0; k < 10; ++k) {
    robot.tick({0.2, 0.0});
  }
  const double heading = robot.pose().yaw;
  begin(turn, wrap_angle(heading + pi));
  std::optional<qrecover::Point2D> rolled;  // where the forward commands have acted
  double reach = 0.0;
  const auto measure = [&](int k) {
    if (k == 2) {
      rolled = qrecover::Point2D{robot.pose().x, robot.pose().y};
    }
    if (rolled) {
      const double across = -std::sin(heading) * (robot.pose().x - rolled->x) +
                            std::cos(heading) * (robot.pose().y - rolled->y);
      reach = std::max(reach, std::fabs(across));
    }
  };
  int k = 0;
  for (; k < 400 && !turn.done(); ++k) {
    robot.tick(step(turn, robot.pose()));
    measure(k + 1);
  }
  for (int i = 0; i < 4; ++i, ++k) {  // the commands in flight
    robot.tick(stop_command);
    measure(k + 1);
  }
  return {reach, turn.status()};
}

}  // namespace

TEST_CASE("turn in place: begun held, it comes to rest first and turns where it rests") {
  TurnInPlaceParams p;
  p.period_s = 0.1;
  p.latency_s = 0.2;
  TurnInPlace<> held(p);
  const auto [held_reach, held_status] = sideways_in_half_turn(
      [](TurnInPlace<>& t, double target) { t.begin_held(target); },
      [](TurnInPlace<>& t, const qrecover::Pose2D& pose) { return t.step(pose); }, held);
  CHECK(held_status == TurnStatus::arrived);
  // A 0.9 motor alone carries the robot 1.7 cm sideways over the half turn (below); the hold,
  // acting 0.2 s late against a steady drift, leaves a third of it.
  CHECK(held_reach < 0.008);

  TurnInPlace<> plain(p);
  const auto [plain_reach, plain_status] = sideways_in_half_turn(
      [](TurnInPlace<>& t, double target) { t.begin(target); },
      [](TurnInPlace<>& t, const qrecover::Pose2D& pose) { return t.step(pose.yaw); }, plain);
  CHECK(plain_status == TurnStatus::arrived);
  INFO("held " << held_reach << " m, plain " << plain_reach << " m");
  CHECK(plain_reach > 0.015);
  CHECK(held_reach < 0.5 * plain_reach);
}

TEST_CASE("turn in place: held on a line, a half turn begun 8 cm off it ends near it") {
  TurnInPlaceParams p;
  p.period_s = 0.1;
  p.latency_s = 0.2;
  const qrecover::StraightLine line({0.0, 0.0}, 0.0);
  // The largest |cross-track| over the turn and where it ends, from 8 cm left of the line.
  const auto half_turn = [&](bool on_line) {
    UnequalMotors robot(0.9, p.latency_s, p.period_s, {0.0, 0.08, 0.0});
    TurnInPlace<> turn(p);
    for (int k = 0; k < 10; ++k) {
      robot.tick({0.2, 0.0});
    }
    if (on_line) {
      turn.begin_held_on(pi, line);
    } else {
      turn.begin_held(pi);
    }
    double reach = 0.0;
    for (int k = 0; k < 400 && !turn.done(); ++k) {
      robot.tick(turn.step(robot.pose()));
      reach = std::max(reach, std::fabs(line.project(robot.pose()).cross_track));
    }
    for (int i = 0; i < 4; ++i) {  // the commands in flight
      robot.tick(stop_command);
      reach = std::max(reach, std::fabs(line.project(robot.pose()).cross_track));
    }
    CHECK(turn.status() == TurnStatus::arrived);
    return std::pair<double, double>{reach, line.project(robot.pose()).cross_track};
  };
  const auto [on_reach, on_end] = half_turn(true);
  const auto [held_reach, held_end] = half_turn(false);
  INFO("on the line: reach " << on_reach << " m, end " << on_end << " m; held where it rests: "
                             << held_reach << " m, " << held_end << " m");
  // Measured: 1.5 cm past the line (the hold acts 0.2 s late), against 6.8 cm held where it
  // rests.
  CHECK(std::fabs(on_end) < 0.025);
  CHECK(on_reach < 0.08);  // never further out than where it rested
  CHECK(std::fabs(held_end) > 0.06);
}

TEST_CASE("turn in place: begun held, it sends stop until the commands in flight and rest_s pass") {
  TurnInPlaceParams p;
  p.period_s = 0.1;
  p.latency_s = 0.2;
  p.rest_s = 0.3;
  TurnInPlace<> turn(p);
  turn.begin_held(pi / 2);
  for (int k = 0; k < 5; ++k) {  // 2 periods of latency, 3 of rest
    CHECK(turn.step(qrecover::Pose2D{0.01 * k, 0.0, 0.0}) == stop_command);
  }
  CHECK(turn.step(qrecover::Pose2D{0.05, 0.0, 0.0}).angular > 0.0);
  CHECK(turn.steps() == 1);  // the rest does not count against the timeout
}

TEST_CASE("turn in place: begun held, it is done once its own commands in flight have acted") {
  TurnInPlaceParams p;
  p.period_s = 0.1;
  p.latency_s = 0.2;
  TurnInPlace<> turn(p);
  TinyTurner robot(deg_to_rad(-10.0), 0.9, p.latency_s, p.period_s);
  turn.begin_held(pi / 2);
  std::optional<double> finished_at;  // the heading when the turn stopped commanding
  std::size_t stops_after = 0;
  for (int k = 0; k < 400 && !turn.done(); ++k) {
    const VelocityCommand c = turn.step(qrecover::Pose2D{0.0, 0.0, robot.yaw()});
    if (turn.status() != TurnStatus::turning) {
      finished_at = finished_at.value_or(robot.yaw());
      CHECK(c == stop_command);
      ++stops_after;
    }
    robot.tick(c);
  }
  REQUIRE(turn.done());
  REQUIRE(turn.status() == TurnStatus::arrived);
  const double done_at = robot.yaw();
  for (int k = 0; k < 10; ++k) {
    robot.tick(stop_command);
  }
  INFO(stops_after << " stops after the finish");
  CHECK(std::fabs(done_at - *finished_at) > 1e-6);  // the commands in flight still turned it
  CHECK(robot.yaw() == done_at);                    // done: nothing of the turn left to act
  CHECK(std::fabs(wrap_angle(done_at - pi / 2)) < p.tolerance_rad);
}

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
  p.rest_s = -1.0;
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.rest_s = -1"));
  p = {};
  p.hold_gain_per_s = std::nan("");
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.hold_gain_per_s"));
  p = {};
  p.latency_s = 100.0;
  CHECK_THAT(message(p), Catch::Contains("TurnInPlaceParams.latency_s = 100"));
  CHECK_THAT(message(p), Catch::Contains("at most 30 control periods"));
}
