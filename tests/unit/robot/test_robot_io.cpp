#include <qrecover/concepts.hpp>
#include <qrecover/robot/robot_io.hpp>

#include <catch2/catch.hpp>

#include "support/qrecover_test/scripted_robot.hpp"
#include "support/qrecover_test/toy_robot.hpp"

#include <cmath>
#include <optional>
#include <string>

using qrecover::EpisodeStart;
using qrecover::is_robot_io_v;
using qrecover::Pose2D;
using qrecover::VelocityCommand;

namespace {

struct Conforming {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};

// Other spellings that still fit.
struct ConstAndByValue {
  Pose2D pose() const { return {}; }  // always valid: converts to optional
  int command(VelocityCommand /*cmd*/) { return 0; }
  int wait_for_tick() { return 1; }  // convertible to bool
  bool begin_episode(EpisodeStart /*start*/) const { return true; }
};

struct MissingPose {
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct MissingCommand {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  bool wait_for_tick() { return true; }
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct MissingWaitForTick {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct MissingBeginEpisode {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
};

// Members present with the wrong types.
struct PoseOfWrongType {
  std::string pose() { return "here"; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct CommandOfWrongArgument {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const std::string& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct WaitReturningVoid {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  void wait_for_tick() {}
  bool begin_episode(const EpisodeStart& /*start*/) { return true; }
};
struct BeginReturningVoid {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  void begin_episode(const EpisodeStart& /*start*/) {}
};
struct BeginWithoutArgument {
  std::optional<Pose2D> pose() { return Pose2D{}; }
  void command(const VelocityCommand& /*cmd*/) {}
  bool wait_for_tick() { return true; }
  bool begin_episode() { return true; }
};

}  // namespace

// C++17 trait: accepted
static_assert(is_robot_io_v<Conforming>);
static_assert(is_robot_io_v<ConstAndByValue>);
static_assert(is_robot_io_v<qrecover_test::ToyRobot>);
static_assert(is_robot_io_v<qrecover_test::ScriptedRobot>);
static_assert(qrecover::check_robot_io<Conforming>());
// rejected: a member missing
static_assert(!is_robot_io_v<MissingPose>);
static_assert(!is_robot_io_v<MissingCommand>);
static_assert(!is_robot_io_v<MissingWaitForTick>);
static_assert(!is_robot_io_v<MissingBeginEpisode>);
// rejected: a member of the wrong type
static_assert(!is_robot_io_v<PoseOfWrongType>);
static_assert(!is_robot_io_v<CommandOfWrongArgument>);
static_assert(!is_robot_io_v<WaitReturningVoid>);
static_assert(!is_robot_io_v<BeginReturningVoid>);
static_assert(!is_robot_io_v<BeginWithoutArgument>);
static_assert(!is_robot_io_v<int>);

#if QRECOVER_HAS_CONCEPTS
// The C++20 concept agrees with the trait on every case.
template <class R>
constexpr bool concept_agrees = qrecover::RobotIO<R> == is_robot_io_v<R>;
static_assert(qrecover::RobotIO<Conforming>);
static_assert(qrecover::RobotIO<qrecover_test::ToyRobot>);
static_assert(concept_agrees<Conforming>);
static_assert(concept_agrees<ConstAndByValue>);
static_assert(concept_agrees<qrecover_test::ToyRobot>);
static_assert(concept_agrees<qrecover_test::ScriptedRobot>);
static_assert(concept_agrees<MissingPose>);
static_assert(concept_agrees<MissingCommand>);
static_assert(concept_agrees<MissingWaitForTick>);
static_assert(concept_agrees<MissingBeginEpisode>);
static_assert(concept_agrees<PoseOfWrongType>);
static_assert(concept_agrees<CommandOfWrongArgument>);
static_assert(concept_agrees<WaitReturningVoid>);
static_assert(concept_agrees<BeginReturningVoid>);
static_assert(concept_agrees<BeginWithoutArgument>);
static_assert(concept_agrees<int>);
#endif

TEST_CASE("the RobotIO checks hold at run time too") {
  // The same answers as the static_asserts above, visible in the test report.
  CHECK(is_robot_io_v<Conforming>);
  CHECK(is_robot_io_v<qrecover_test::ToyRobot>);
  CHECK_FALSE(is_robot_io_v<MissingPose>);
  CHECK_FALSE(is_robot_io_v<MissingCommand>);
  CHECK_FALSE(is_robot_io_v<MissingWaitForTick>);
  CHECK_FALSE(is_robot_io_v<MissingBeginEpisode>);
}

TEST_CASE("episode modes have names") {
  CHECK(std::string(qrecover::to_string(qrecover::EpisodeMode::train)) == "train");
  CHECK(std::string(qrecover::to_string(qrecover::EpisodeMode::evaluate)) == "evaluate");
}

TEST_CASE("the toy robot drives an exact arc with its turn-rate bias") {
  qrecover_test::ToyRobot robot;  // -10 deg/s bias, 0.2 s period
  REQUIRE(robot.begin_episode(EpisodeStart{}));
  robot.command({0.2, 0.0});
  REQUIRE(robot.wait_for_tick());
  // Arc of radius v / |w| = 0.2 / (10 deg/s): after 0.2 s the yaw is -2 deg.
  const double w = qrecover::deg_to_rad(-10.0);
  const double r = 0.2 / w;
  const std::optional<Pose2D> p = robot.pose();
  REQUIRE(p);
  CHECK(p->yaw == Approx(qrecover::deg_to_rad(-2.0)));
  CHECK(p->x == Approx(r * std::sin(w * 0.2)));
  CHECK(p->y == Approx(-r * (std::cos(w * 0.2) - 1.0)));
  CHECK(p->y < 0.0);  // drifts to the right
  // with the bias cancelled it drives straight
  robot.begin_episode(EpisodeStart{});
  robot.command({0.2, -w});
  for (int i = 0; i < 10; ++i) {
    robot.wait_for_tick();
  }
  CHECK(robot.true_pose().x == Approx(0.4));
  CHECK(robot.true_pose().y == Approx(0.0).margin(1e-12));
  // stopped, it does not move (the bias is a drive fault)
  robot.command(qrecover::stop_command);
  robot.wait_for_tick();
  CHECK(robot.true_pose().x == Approx(0.4));
}
