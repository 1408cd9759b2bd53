// The learner node's driving over a real rosmaster: zero velocity when the fake Magni dies, on
// SIGINT, without a clock or with a frozen one; one driver per robot; a pose that jumps; the
// shuttle and operator resets. One test case per process (ctest runs each alone, inside a
// private network namespace).
#include "qrecover_ros_test/nodes_world.hpp"
#include "qrecover_ros_test/pose_source.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/table_file.hpp>
#include <qrecover/io/table_lock.hpp>

#include <std_srvs/Trigger.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

using namespace qrecover_ros_test;

TEST_CASE(
    "nodes: when the fake Magni dies /cmd_vel reads zero within 0.5 s and the aborted episode's "
    "updates are kept",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});
  const std::filesystem::path table = w.dir.path() / "magni.qtable";
  w.start_learner({"_episodes:=100", "_eval_every:=0", "_qtable_path:=" + table.string()});
  REQUIRE(moving_for(*w.probe, 1.0));
  REQUIRE(!w.probe->cmds().back().zero());

  w.fake.signal(SIGKILL);  // odometry, tf and the clock stop at once
  const Clock::time_point died = Clock::now();
  REQUIRE(w.fake.wait_exit(5.0));
  const ZeroAfter z = zero_after_waiting(*w.probe, died, 1.0);
  REQUIRE(z.first_zero_s);
  INFO("first zero " << *z.first_zero_s << " s after the fake Magni died");
  CHECK(*z.first_zero_s < 0.5);
  CHECK(z.moving_after == 0);
  CHECK(w.probe->cmds().back().zero());
  CHECK(w.learner.running());  // it holds still and waits for the odometry to come back

  // The first episode, cut by the lost pose, is a training episode whose updates are kept: the
  // saved table counts it and has its visits (docs/magni.md, "An aborted episode").
  REQUIRE(wait_until([&] { return !w.probe->episodes().empty(); }, 30.0));
  const Episode aborted = w.probe->episodes().front();
  CHECK(field(aborted.json, "end") == "aborted");
  CHECK(field(aborted.json, "abort_reason") == "stale_pose");
  CHECK(aborted.training_episodes == 1);
  const double learned_steps = number_field(aborted.json, "learned_steps");
  CHECK(learned_steps > 0);
  CHECK(wait_until([&] { return has(w.learner.log_text(), "learned steps stay in the table"); },
                   10.0));
  // Saved after the episode's message: wait for it.
  REQUIRE(wait_until([&] { return std::filesystem::exists(table); }, 10.0));
  const qrecover::io::LoadedTable saved = qrecover::io::load_table(table);
  CHECK(saved.meta.training_episodes == 1);
  std::uint64_t visits = 0;
  for (std::size_t s = 0; s < saved.table.states(); ++s) {
    for (std::size_t a = 0; a < saved.table.actions(); ++a) {
      visits += saved.table.visits(s, a);
    }
  }
  CHECK(visits > 0);
  // A step learns once, and once more when the lane refused its action (best's lane learns the
  // refusal, LaneParams::learn_refusals; like every update, only at a step that got its pose).
  CHECK(static_cast<double>(visits) <=
        learned_steps + number_field(aborted.json, "shielded_steps"));

  w.learner.signal(SIGINT);
  const std::optional<int> status = w.learner.wait_exit(10.0);
  REQUIRE(status);
  CHECK(*status == 0);
}

TEST_CASE("nodes: SIGINT to the learner leaves a zero /cmd_vel as the last command", "[ros]") {
  World w(/*sim_time=*/false);  // the wall clock, as on the robot
  w.start_fake({"_bias_deg_s:=-10"});
  w.start_learner({"_episodes:=100", "_eval_every:=0"});
  REQUIRE(moving_for(*w.probe, 1.5));
  REQUIRE(!w.probe->cmds().back().zero());

  const Clock::time_point interrupted = Clock::now();
  w.learner.signal(SIGINT);
  const std::optional<int> status = w.learner.wait_exit(10.0);
  REQUIRE(status);
  CHECK(*status == 0);
  const ZeroAfter z = zero_after_waiting(*w.probe, interrupted, 0.3);
  REQUIRE(z.first_zero_s);
  CHECK(z.moving_after == 0);
  CHECK(w.probe->cmds().back().zero());
  CHECK(w.probe->markers() > 0);
  CHECK(w.probe->targets() > 0);
}

TEST_CASE("nodes: shuttle and operator resets start each episode on a line", "[ros]") {
  World w(/*sim_time=*/true);
  // A damaged Magni: the turn on the spot must close against the bias (the proportional turn
  // it replaced stopped 5 degrees short of the line and turned until its timeout). Its latency
  // is the one the learner assumes (magni_defaults.hpp).
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=10"});

  // Shuttle: after each run the robot turns on the spot and drives the line back.
  w.start_learner({"_mode:=train", "_episode_reset:=shuttle", "_episodes:=4", "_eval_every:=0",
                   "_episode_length_m:=2.0"});
  const std::optional<int> status = w.learner.wait_exit(120.0);
  REQUIRE(status);
  CHECK(*status == 0);
  std::vector<Episode> episodes = w.probe->episodes();
  REQUIRE(episodes.size() == 4);
  const auto check_leg = [](const Episode& e, double length_m) {
    CAPTURE(e.json);
    CHECK(field(e.json, "end") == "terminated");
    CHECK(number_field(e.json, "progress_m") >= length_m);
    // In best's 5 cm lane, with the prediction's slack (the simulator: 40 mm). Told a latency
    // the fake did not have, legs went 0.9-1.5 m off and some never reached their end.
    CHECK(number_field(e.json, "max_abs_cross_track_m") < 0.08);
  };
  for (const Episode& e : episodes) {
    check_leg(e, 2.0);
  }
  CHECK_FALSE(has(w.learner.log_text(), "shuttle turn did not finish"));
  const std::vector<double> lines = w.probe->target_headings();
  const std::vector<double> starts = w.probe->start_yaws();
  REQUIRE(lines.size() == 4);
  REQUIRE(starts.size() == 4);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    CAPTURE(i, lines[i], starts[i]);
    CHECK(std::fabs(qrecover::wrap_angle(lines[i] - lines[i - 1] - qrecover::pi)) < 1e-6);
    // Faces the line back within the turn's tolerance (0.05 rad) when the leg starts.
    CHECK(std::fabs(qrecover::wrap_angle(starts[i] - lines[i])) < 0.06);
  }

  // Operator: nothing moves until the start service is called.
  const std::size_t moved_by_shuttle = moving_count(*w.probe);
  w.start_learner({"_mode:=train", "_episode_reset:=operator", "_episodes:=1", "_eval_every:=0",
                   "_episode_length_m:=1.0"},
                  "learner_operator.log");
  ros::ServiceClient start =
      w.nh->serviceClient<std_srvs::Trigger>("/qrecover_magni_node/start_episode");
  REQUIRE(start.waitForExistence(ros::Duration(20.0)));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  CHECK(w.probe->episodes().size() == 4);
  CHECK(w.learner.running());
  CHECK(moving_count(*w.probe) == moved_by_shuttle);  // held still while waiting for the operator
  std_srvs::Trigger trigger;
  REQUIRE(start.call(trigger));
  CHECK(trigger.response.success);
  const std::optional<int> status2 = w.learner.wait_exit(60.0);
  REQUIRE(status2);
  CHECK(*status2 == 0);
  episodes = w.probe->episodes();
  REQUIRE(episodes.size() == 5);
  check_leg(episodes.back(), 1.0);
  CHECK(moving_count(*w.probe) > moved_by_shuttle);
}

TEST_CASE("nodes: with /use_sim_time and no /clock a fresh pose still gives zero /cmd_vel",
          "[ros]") {
  World w(/*sim_time=*/true);  // and nobody publishes /clock: a roscore left from a sim run
  PoseSource source(*w.nh, /*odom=*/true, /*tf=*/false);
  start_clocked_learner(w);
  REQUIRE(wait_until([&] { return !w.probe->cmds().empty(); }, 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // the node sees no clock
  REQUIRE(last_command_zero(*w.probe));  // so every motion has its zero after it
  const std::vector<Cmd> cmds = w.probe->cmds();
  // Whatever moved was followed by a zero within 0.5 s, and nothing moved after it.
  double longest_s = 0.0;
  for (const Cmd& c : cmds) {
    if (!c.zero()) {
      const ZeroAfter z = zero_after(cmds, c.at);
      REQUIRE(z.first_zero_s);
      longest_s = std::max(longest_s, *z.first_zero_s);
      CHECK(z.moving_after == 0);
    }
  }
  INFO("longest motion before a zero " << longest_s << " s");
  CHECK(longest_s < 0.5);
  CHECK(cmds.back().zero());
  CHECK(has(w.learner.log_text(), "ROS time has not moved"));
  CHECK(w.learner.running());  // it waits for the clock
}

TEST_CASE("nodes: a /clock frozen mid-episode with a fresh pose gives zero /cmd_vel within 0.5 s",
          "[ros]") {
  World w(/*sim_time=*/true);
  PoseSource source(*w.nh, /*odom=*/true, /*tf=*/false, /*clock=*/true);
  start_clocked_learner(w);
  REQUIRE(moving_for(*w.probe, 1.0));
  REQUIRE(!w.probe->cmds().back().zero());

  source.pause_clock(true);  // /odom stays fresh
  const Clock::time_point frozen = Clock::now();
  const ZeroAfter z = zero_after_waiting(*w.probe, frozen, 1.0);
  REQUIRE(z.first_zero_s);
  INFO("first zero " << *z.first_zero_s << " s after the clock froze");
  CHECK(*z.first_zero_s < 0.5);
  CHECK(z.moving_after == 0);
  CHECK(w.probe->cmds().back().zero());
  CHECK(has(w.learner.log_text(), "ROS time has not moved"));
  REQUIRE(w.learner.running());

  // The clock runs again: so does the learner.
  const std::size_t before = w.probe->cmds().size();
  source.pause_clock(false);
  CHECK(wait_until(
      [&] {
        const std::vector<Cmd> cmds = w.probe->cmds();
        return cmds.size() > before && !cmds.back().zero();
      },
      5.0));
}

TEST_CASE("nodes: one driver per robot (another cmd_vel publisher or the same name ends the run)",
          "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});

  // Another node (this test) publishes /cmd_vel while the learner drives.
  w.start_learner({"_episodes:=100", "_eval_every:=0"});
  REQUIRE(moving_for(*w.probe, 1.0));
  ros::Publisher other = w.nh->advertise<geometry_msgs::Twist>("cmd_vel", 10);
  geometry_msgs::Twist twist;
  twist.linear.x = 0.1;
  // Until the learner says it saw us (connections take a moment); its zeros come after.
  CHECK(wait_until(
      [&] {
        other.publish(twist);
        return has(w.learner.log_text(), "another node");
      },
      10.0));
  other.shutdown();
  const std::optional<int> status = w.learner.wait_exit(10.0);
  REQUIRE(status);
  CHECK(*status != 0);
  CHECK(has(w.learner.log_text(), "another node (/qrecover_nodes_test) publishes /cmd_vel"));
  CHECK(last_command_zero(*w.probe));

  // A second learner under another name on the same table: refused before it moves, naming the
  // first one's pid; the first drives on.
  const std::string table = (w.dir.path() / "magni.qtable").string();
  w.start_learner({"_episodes:=100", "_eval_every:=0", "_qtable_path:=" + table}, "owner.log");
  const std::size_t episodes_before = w.probe->episodes().size();
  REQUIRE(wait_until([&] { return w.probe->episodes().size() > episodes_before; }, 30.0));
  {
    Process second(
        {"qrecover_magni_node", "__name:=second_learner", "_episodes:=1", "_qtable_path:=" + table},
        w.dir.path() / "second_table.log");
    const std::optional<int> refused = second.wait_exit(20.0);
    REQUIRE(refused);
    CHECK(*refused != 0);
    CHECK(has(second.log_text(), fmt::format("in use by another process (pid {})",
                                             static_cast<long>(w.learner.pid()))));
  }
  const std::size_t moved_before = moving_count(*w.probe);
  CHECK(wait_until([&] { return moving_count(*w.probe) > moved_before + 5; }, 10.0));
  CHECK(w.learner.running());

  // A second learner under the same name: roscpp shuts the first down, which must not pass for
  // a normal end.
  const std::size_t moved = moving_count(*w.probe);
  w.start_learner({"_episodes:=100", "_eval_every:=0"}, "first.log");
  REQUIRE(wait_until([&] { return moving_count(*w.probe) > moved + 5; }, 30.0));
  Process second({"qrecover_magni_node", "_episodes:=100", "_eval_every:=0"},
                 w.dir.path() / "second.log");
  const std::optional<int> first = w.learner.wait_exit(20.0);
  REQUIRE(first);
  CHECK(*first != 0);
  CHECK(has(w.learner.log_text(), "shut this node down from outside"));
  second.stop();
}

TEST_CASE(
    "nodes: magni_learn.launch twice leaves the base a zero (the first replaced and the "
    "second refused by its table)",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});
  const std::vector<std::string> args = {"episode_reset:=service", "episodes:=100",
                                         "eval_every:=0"};
  const auto with_table = [&](const std::string& name) {
    std::vector<std::string> a = args;
    a.push_back("qtable_path:=" + (w.dir.path() / name).string());
    return a;
  };
  Process first = roslaunch(w, "magni_learn.launch", with_table("first.qtable"), "launch1.log");
  REQUIRE(moving_for(*w.probe, 1.0));
  // The second launch's table is in use (held here, as the first learner's own would be while
  // it stops): refused, after its start has shut the first one down.
  const qrecover::io::TableLock held =
      qrecover::io::TableLock::acquire(w.dir.path() / "second.qtable");
  Process second = roslaunch(w, "magni_learn.launch", with_table("second.qtable"), "launch2.log");
  REQUIRE(first.wait_exit(60.0));
  REQUIRE(second.wait_exit(60.0));
  CHECK(has(first.log_text(), "the master shut this node down from outside"));
  CHECK(has(second.log_text(), "in use by another process"));

  REQUIRE(w.fake.running());
  CHECK(base_last_received_zero(w));
}

TEST_CASE("nodes: a pose that jumps mid-episode stops the learner naming the jump", "[ros]") {
  World w(/*sim_time=*/false);
  PoseSource source(*w.nh, /*odom=*/true, /*tf=*/false);
  start_clocked_learner(w);  // a shuttle line, /odom only
  REQUIRE(moving_for(*w.probe, 0.5));
  source.set_odom({5.0, 2.0, 0.5});  // 4 m away at once: carried back, or the odometry restarted
  const std::optional<int> status = w.learner.wait_exit(20.0);
  REQUIRE(status);
  CHECK(*status == 3);
  CHECK(has(w.learner.log_text(), "the pose jumped 4.00 m and 0 deg during an episode"));
  CHECK(has(w.learner.log_text(), "start the node again"));
  CHECK(last_command_zero(*w.probe));
}

TEST_CASE("nodes: an odometry restarted during the shuttle's turn stops the learner naming it",
          "[ros]") {
  World w(/*sim_time=*/true);
  const std::vector<std::string> fake = {"_bias_deg_s:=-10", "_time_scale:=5"};
  w.start_fake(fake);
  w.start_learner(
      {"_episode_reset:=shuttle", "_episodes:=4", "_eval_every:=0", "_episode_length_m:=1.5"});
  // The turn has begun once a command turns on the spot after the first episode (a slow forward
  // speed at most: the hold that brings the robot back onto its line, TurnInPlace's
  // max_hold_speed_m_s; the learner drives at 0.2 m/s).
  REQUIRE(wait_until([&] { return !w.probe->episodes().empty(); }, 60.0));
  const Clock::time_point ended = Clock::now();
  // Standard output to a file: the episode's line is there while the node runs.
  CHECK(wait_until([&] { return has(w.learner.log_text(), "qrecover: training episode "); }, 10.0));
  REQUIRE(wait_until(
      [&] {
        for (const Cmd& c : w.probe->cmds()) {
          if (c.at > ended && std::fabs(c.linear) <= 0.05 && c.angular != 0.0) {
            return true;
          }
        }
        return false;
      },
      20.0));
  // The base restarts: its odometry starts again at the origin, 1.5 m back along the line.
  w.fake.signal(SIGKILL);
  REQUIRE(w.fake.wait_exit(5.0));
  w.start_fake(fake, "fake2.log");
  const std::optional<int> status = w.learner.wait_exit(30.0);
  REQUIRE(status);
  CHECK(*status == 3);
  const std::string log = w.learner.log_text();
  CHECK(has(log, "during the shuttle's turn between episodes"));
  CHECK(has(log, "the base restarted its odometry"));
  CHECK(w.probe->episodes().size() == 1);  // no line driven in the new frame
  CHECK(base_last_received_zero(w));
}
