// MagniRobotIO against a real rosmaster: command shaping, the wall-clock staleness stop, the
// non-finite pose, tf preferred over /odom, sim time, and the stop request.
// One test case per process (ctest runs each alone, inside a private network namespace).
#include "qrecover_magni/magni_robot_io.hpp"
#include "qrecover_ros_test/harness.hpp"
#include "qrecover_ros_test/listener.hpp"
#include "qrecover_ros_test/pose_source.hpp"

#include <catch2/catch.hpp>

#include <geometry_msgs/Twist.h>

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

namespace {

using namespace qrecover_ros_test;
using qrecover::Pose2D;
using qrecover::VelocityCommand;
using qrecover::magni::MagniIOParams;
using qrecover::magni::MagniRobotIO;

struct Sent {
  Clock::time_point at;
  double linear;
  double angular;
};

/// Records /cmd_vel on its own queue and thread (the IO under test spins the global queue).
class CmdRecorder {
public:
  explicit CmdRecorder(ros::NodeHandle& nh) {
    sub_ =
        listener_.subscribe<geometry_msgs::Twist>(nh, "cmd_vel", this, &CmdRecorder::on_cmd, 100);
    listener_.start();
  }
  ~CmdRecorder() { listener_.stop(); }
  std::vector<Sent> all() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return sent_;
  }
  std::size_t connected() const { return sub_.getNumPublishers(); }

private:
  void on_cmd(const geometry_msgs::Twist::ConstPtr& m) {
    const std::lock_guard<std::mutex> lock(mutex_);
    sent_.push_back({Clock::now(), m->linear.x, m->angular.z});
  }
  Listener listener_;
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<Sent> sent_;
};

/// Master + this process as a node; torn down in reverse order.
struct RosFixture {
  explicit RosFixture(bool sim_time = false) : master(dir) {
    int argc = 1;
    char name[] = "qrecover_magni_io_test";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "qrecover_magni_io_test", ros::init_options::NoSigintHandler);
    REQUIRE(wait_until([] { return ros::master::check(); }, 10.0));
    ros::param::set("/use_sim_time", sim_time);
    nh = std::make_unique<ros::NodeHandle>();
  }
  ~RosFixture() {
    nh.reset();
    ros::shutdown();
  }
  TempDir dir;
  RosMaster master;
  std::unique_ptr<ros::NodeHandle> nh;
};

bool same(double a, double b) { return std::fabs(a - b) < 1e-9; }

MagniIOParams odom_only() {
  MagniIOParams p;
  p.use_tf = false;
  p.control_period_s = 0.1;
  return p;
}

}  // namespace

TEST_CASE("magni_io: commands are shaped and a stale pose gives zero velocity within 0.5 s",
          "[ros]") {
  RosFixture ros_;
  CmdRecorder recorder(*ros_.nh);
  PoseSource source(*ros_.nh, /*odom=*/true, /*tf=*/false);
  MagniIOParams params = odom_only();
  params.handicap.bias_rad_s = qrecover::deg_to_rad(10.0);
  MagniRobotIO io(*ros_.nh, ros::NodeHandle("~"), params);
  REQUIRE(wait_until([&] { return recorder.connected() > 0 && io.pose_fresh(); }, 10.0));

  const std::optional<Pose2D> p = io.pose();
  REQUIRE(p);
  CHECK(p->x == Approx(1.0));
  CHECK(p->y == Approx(2.0));
  CHECK(p->yaw == Approx(0.5));

  io.command({0.2, 0.0});  // the handicap adds its bias
  REQUIRE(wait_until([&] { return !recorder.all().empty(); }, 5.0));
  CHECK(recorder.all().back().linear == Approx(0.2));
  CHECK(recorder.all().back().angular == Approx(qrecover::deg_to_rad(10.0)));

  io.command({5.0, 9.0});  // beyond the Magni's limits
  REQUIRE(wait_until([&] { return recorder.all().size() >= 2; }, 5.0));
  CHECK(recorder.all().back().linear == Approx(1.0));
  CHECK(recorder.all().back().angular == Approx(2.0));

  // A careless caller keeps asking for motion; the odometry then stops.
  const auto drive = [&](double seconds, bool* saw_no_pose) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
      if (!io.pose() && saw_no_pose != nullptr) {
        *saw_no_pose = true;
      }
      io.command({0.3, 0.1});
      REQUIRE(io.wait_for_tick());
    }
  };
  drive(0.5, nullptr);
  CHECK_FALSE(same(recorder.all().back().linear, 0.0));
  source.pause_odom(true);
  const Clock::time_point died = Clock::now();
  bool saw_no_pose = false;
  drive(1.5, &saw_no_pose);
  CHECK(saw_no_pose);
  CHECK_FALSE(io.pose());

  const std::vector<Sent> sent = recorder.all();
  std::optional<double> first_zero_s;
  std::size_t moving_after_zero = 0;
  for (const Sent& s : sent) {
    if (s.at < died) {
      continue;
    }
    const bool zero = same(s.linear, 0.0) && same(s.angular, 0.0);
    const double t = std::chrono::duration<double>(s.at - died).count();
    if (zero && !first_zero_s) {
      first_zero_s = t;
    } else if (!zero && first_zero_s) {
      ++moving_after_zero;
    }
  }
  REQUIRE(first_zero_s);
  INFO("first zero cmd_vel " << *first_zero_s << " s after the odometry stopped");
  CHECK(*first_zero_s < 0.5);
  CHECK(moving_after_zero == 0);
  CHECK(same(sent.back().linear, 0.0));
  CHECK(same(sent.back().angular, 0.0));

  // The odometry comes back: motion is allowed again.
  source.pause_odom(false);
  REQUIRE(wait_until([&] { return io.pose_fresh(); }, 5.0));
  io.command({0.2, 0.0});
  REQUIRE(wait_until([&] { return !same(recorder.all().back().linear, 0.0); }, 5.0));
}

TEST_CASE("magni_io: a non-finite pose is no pose and gives zero velocity", "[ros]") {
  RosFixture ros_;
  CmdRecorder recorder(*ros_.nh);
  PoseSource source(*ros_.nh, true, false);
  MagniRobotIO io(*ros_.nh, ros::NodeHandle("~"), odom_only());
  REQUIRE(wait_until([&] { return recorder.connected() > 0 && io.pose_fresh(); }, 10.0));
  io.command({0.2, 0.1});
  REQUIRE(wait_until([&] { return !recorder.all().empty(); }, 5.0));
  CHECK(recorder.all().back().linear == Approx(0.2));

  // Waits on what the IO says, not a sleep: a late message cannot pass for the one expected.
  source.set_odom({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  const std::string not_finite = "the pose from /odom is not finite (x nan, y 0, yaw 0)";
  REQUIRE(wait_until([&] { return io.why_no_pose() == not_finite; }, 5.0));
  CHECK_FALSE(io.pose());
  const std::size_t before = recorder.all().size();
  io.command({0.2, 0.1});
  REQUIRE(wait_until([&] { return recorder.all().size() > before; }, 5.0));
  CHECK(same(recorder.all().back().linear, 0.0));
  CHECK(same(recorder.all().back().angular, 0.0));

  source.set_odom({0.0, 0.0, std::numeric_limits<double>::infinity()});
  REQUIRE(wait_until(
      [&] { return io.why_no_pose() == "the pose from /odom is not finite (x 0, y 0, yaw nan)"; },
      5.0));
  CHECK_FALSE(io.pose());
  source.pause_odom(true);
  REQUIRE(wait_until([&] { return io.why_no_pose().find("no pose newer than") == 0; }, 5.0));
}

TEST_CASE("magni_io: tf is preferred and /odom is the fallback", "[ros]") {
  RosFixture ros_;
  PoseSource source(*ros_.nh, true, true);
  source.set_tf({3.0, 0.0, 0.0});
  source.set_odom({-3.0, 0.0, 0.0});
  MagniIOParams params;  // tf and odom
  MagniRobotIO io(*ros_.nh, ros::NodeHandle("~"), params);
  REQUIRE(wait_until([&] { return io.pose() && io.pose()->x > 2.0; }, 10.0));
  source.pause_tf(true);
  REQUIRE(wait_until([&] { return io.pose() && io.pose()->x < -2.0; }, 5.0));
  source.pause_odom(true);
  REQUIRE(wait_until([&] { return !io.pose(); }, 5.0));
  source.pause_tf(false);
  REQUIRE(wait_until([&] { return io.pose() && io.pose()->x > 2.0; }, 5.0));
}

TEST_CASE("magni_io: ticks follow sim time and a stopped clock does not freeze the wait", "[ros]") {
  RosFixture ros_(/*sim_time=*/true);
  PoseSource source(*ros_.nh, true, false, /*clock=*/true, /*clock_scale=*/5.0);
  REQUIRE(wait_until([] { return ros::Time::now().toSec() > 1000.0; }, 10.0));
  MagniIOParams params = odom_only();
  params.control_period_s = 0.5;  // sim seconds; 0.1 s of wall time at 5x
  MagniRobotIO io(*ros_.nh, ros::NodeHandle("~"), params);
  REQUIRE(wait_until([&] { return io.pose_fresh(); }, 10.0));

  REQUIRE(io.wait_for_tick());  // aligns with the schedule
  const double t0 = ros::Time::now().toSec();
  for (int i = 0; i < 4; ++i) {
    REQUIRE(io.wait_for_tick());
  }
  const double t1 = ros::Time::now().toSec();
  CHECK(t1 - t0 >= 4 * 0.5 - 1e-6);  // four periods of sim time passed

  // The simulator dies: clock and odometry stop. Each wait must still end.
  source.pause_clock(true);
  source.pause_odom(true);
  const Clock::time_point stopped = Clock::now();
  for (int i = 0; i < 3; ++i) {
    REQUIRE(io.wait_for_tick());
  }
  CHECK(seconds_since(stopped) < 5.0);
  CHECK_FALSE(io.pose());
  CHECK(io.last_sent() == qrecover::stop_command);
}

TEST_CASE("magni_io: a stop request ends the wait and leaves zero velocity", "[ros]") {
  RosFixture ros_;
  CmdRecorder recorder(*ros_.nh);
  PoseSource source(*ros_.nh, true, false);
  MagniRobotIO io(*ros_.nh, ros::NodeHandle("~"), odom_only());
  REQUIRE(wait_until([&] { return recorder.connected() > 0 && io.pose_fresh(); }, 10.0));
  io.command({0.2, 0.0});
  REQUIRE(io.wait_for_tick());
  REQUIRE(wait_until([&] { return !recorder.all().empty(); }, 5.0));
  CHECK_FALSE(same(recorder.all().back().linear, 0.0));
  MagniRobotIO::request_stop();
  CHECK_FALSE(io.wait_for_tick());
  CHECK_FALSE(io.begin_episode({}));
  io.stop_and_flush();
  REQUIRE(wait_until([&] { return same(recorder.all().back().linear, 0.0); }, 5.0));
  CHECK(same(recorder.all().back().angular, 0.0));
}
