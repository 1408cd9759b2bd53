// The learner node against the fake Magni node, over a real rosmaster: it learns and saves its
// table, a restarted learner resumes, a dead odometry source gives zero velocity within
// 0.5 s, SIGINT leaves zero velocity, and the path and marker topics carry messages.
// One test case per process (ctest runs each alone, inside a private network namespace).
#include "qrecover_ros_test/harness.hpp"
#include "qrecover_ros_test/pose_source.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/table_file.hpp>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using namespace qrecover_ros_test;

struct Cmd {
  Clock::time_point at;
  double linear;
  double angular;
  bool zero() const { return linear == 0.0 && angular == 0.0; }
};

struct Episode {
  std::string json;
  std::string mode;
  bool passed = false;
  std::size_t training_episodes = 0;
};

/// The value of `key` in the node's flat JSON object, without quotes ("" when absent).
/// A field of the learner's episode JSON as text ("" when absent): strings unquoted, the rest
/// as JSON writes them.
std::string field(const std::string& json, const std::string& key) {
  const nlohmann::json doc = nlohmann::json::parse(json);
  const auto it = doc.find(key);
  if (it == doc.end()) {
    return {};
  }
  return it->is_string() ? it->get<std::string>() : it->dump();
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Watches the learner's topics on its own queue and thread.
class Probe {
public:
  explicit Probe(ros::NodeHandle& nh) {
    cmd_ = subscribe<geometry_msgs::Twist>(nh, "cmd_vel", &Probe::on_cmd);
    episode_ = subscribe<std_msgs::String>(nh, "qrecover/episode", &Probe::on_episode);
    trajectory_ = subscribe<nav_msgs::Path>(nh, "qrecover/trajectory", &Probe::on_trajectory);
    target_ = subscribe<nav_msgs::Path>(nh, "qrecover/target_path", &Probe::on_target);
    markers_ =
        subscribe<visualization_msgs::MarkerArray>(nh, "qrecover/markers", &Probe::on_markers);
    spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
    spinner_->start();
  }
  ~Probe() { spinner_->stop(); }

  std::vector<Cmd> cmds() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return cmds_;
  }
  std::vector<Episode> episodes() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return episodes_;
  }
  std::size_t trajectories() const { return trajectories_; }
  std::size_t trajectory_poses() const { return trajectory_poses_; }
  std::size_t targets() const { return targets_; }
  /// The heading of every target line, and the robot's heading at the first step of every
  /// episode (the first trajectory of one pose), in order.
  std::vector<double> target_headings() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return target_headings_;
  }
  std::vector<double> start_yaws() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return start_yaws_;
  }
  std::size_t markers() const { return markers_seen_; }

private:
  template <class M>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic,
                            void (Probe::*cb)(const typename M::ConstPtr&)) {
    ros::SubscribeOptions o = ros::SubscribeOptions::create<M>(
        topic, 1000, boost::bind(cb, this, boost::placeholders::_1), ros::VoidPtr(), &queue_);
    return nh.subscribe(o);
  }
  void on_cmd(const geometry_msgs::Twist::ConstPtr& m) {
    const std::lock_guard<std::mutex> lock(mutex_);
    cmds_.push_back({Clock::now(), m->linear.x, m->angular.z});
  }
  void on_episode(const std_msgs::String::ConstPtr& m) {
    Episode e;
    e.json = m->data;
    e.mode = field(m->data, "mode");
    e.passed = field(m->data, "passed") == "true";
    e.training_episodes = std::stoul(field(m->data, "training_episodes"));
    const std::lock_guard<std::mutex> lock(mutex_);
    episodes_.push_back(e);
  }
  static double yaw_of(const geometry_msgs::PoseStamped& p) {
    const auto& q = p.pose.orientation;
    return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  }
  void on_trajectory(const nav_msgs::Path::ConstPtr& m) {
    if (m->poses.size() == 1) {
      const std::lock_guard<std::mutex> lock(mutex_);
      start_yaws_.push_back(yaw_of(m->poses.front()));
    }
    ++trajectories_;
    trajectory_poses_ = std::max<std::size_t>(trajectory_poses_.load(), m->poses.size());
  }
  void on_target(const nav_msgs::Path::ConstPtr& m) {
    if (!m->poses.empty()) {
      const std::lock_guard<std::mutex> lock(mutex_);
      target_headings_.push_back(yaw_of(m->poses.front()));
    }
    targets_ += m->poses.empty() ? 0 : 1;
  }
  void on_markers(const visualization_msgs::MarkerArray::ConstPtr& m) {
    markers_seen_ += m->markers.empty() ? 0 : 1;
  }

  ros::CallbackQueue queue_;
  ros::Subscriber cmd_, episode_, trajectory_, target_, markers_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::mutex mutex_;
  std::vector<Cmd> cmds_;
  std::vector<Episode> episodes_;
  std::vector<double> target_headings_;
  std::vector<double> start_yaws_;
  std::atomic<std::size_t> trajectories_{0};
  std::atomic<std::size_t> trajectory_poses_{0};
  std::atomic<std::size_t> targets_{0};
  std::atomic<std::size_t> markers_seen_{0};
};

struct World {
  explicit World(bool sim_time) : master(dir) {
    int argc = 1;
    char name[] = "qrecover_nodes_test";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "qrecover_nodes_test", ros::init_options::NoSigintHandler);
    REQUIRE(wait_until([] { return ros::master::check(); }, 10.0));
    ros::param::set("/use_sim_time", sim_time);
    nh = std::make_unique<ros::NodeHandle>();
    probe = std::make_unique<Probe>(*nh);
  }
  ~World() {
    learner.stop();
    fake.stop();
    // Shown by ctest --output-on-failure when the test fails.
    const std::string text = logs();
    std::fprintf(stderr, "--- node logs (tail) ---\n%s\n",
                 text.substr(text.size() > 6000 ? text.size() - 6000 : 0).c_str());
    probe.reset();
    nh.reset();
    ros::shutdown();
  }
  void start_fake(std::vector<std::string> args, const std::string& log = "fake.log") {
    args.insert(args.begin(), "qrecover_fake_magni");
    fake = Process(args, dir.path() / log);
  }
  void start_learner(std::vector<std::string> args, const std::string& log = "learner.log") {
    // Private parameters outlive the node on the parameter server: start each run clean.
    ros::param::del("/qrecover_magni_node");
    args.insert(args.begin(), "qrecover_magni_node");
    learner = Process(args, dir.path() / log);
  }
  std::string logs() { return "fake:\n" + fake.log_text() + "\nlearner:\n" + learner.log_text(); }

  TempDir dir;
  RosMaster master;
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<Probe> probe;
  Process fake;
  Process learner;
};

/// Seconds from `t0` to the first zero command after it, and whether anything moved later.
struct ZeroAfter {
  std::optional<double> first_zero_s;
  std::size_t moving_after = 0;
};
ZeroAfter zero_after(const std::vector<Cmd>& cmds, Clock::time_point t0) {
  ZeroAfter r;
  for (const Cmd& c : cmds) {
    if (c.at < t0) {
      continue;
    }
    if (c.zero() && !r.first_zero_s) {
      r.first_zero_s = std::chrono::duration<double>(c.at - t0).count();
    } else if (!c.zero() && r.first_zero_s) {
      ++r.moving_after;
    }
  }
  return r;
}

bool moving_for(Probe& probe, double seconds) {
  return wait_until(
      [&] {
        const auto cmds = probe.cmds();
        std::size_t moving = 0;
        for (const Cmd& c : cmds) {
          moving += c.zero() ? 0 : 1;
        }
        return moving > 0 && seconds_since(cmds.front().at) > seconds;
      },
      30.0);
}

}  // namespace

TEST_CASE("nodes: the learner learns against a biased fake Magni and a restarted one resumes",
          "[ros]") {
  World w(/*sim_time=*/true);
  const std::string table = (w.dir.path() / "magni.qtable").string();
  const std::string csv = (w.dir.path() / "run.csv").string();
  // x5: fast, yet leaves the learner slack on a loaded CI machine (latency hurts learning).
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});
  // The simulator (docs/simulator.md) learns this in a median of 2 and a p90 of 4 training
  // episodes; 12 leaves room for ROS timing.
  const std::size_t budget = 12;
  w.start_learner({"_config:=optimized", "_episodes:=" + std::to_string(budget), "_eval_every:=2",
                   "_stop_when_passed:=true", "_seed:=3", "_qtable_path:=" + table,
                   "_trajectory_csv:=" + csv});
  const std::optional<int> status = w.learner.wait_exit(240.0);
  REQUIRE(status);
  CHECK(*status == 0);

  const std::vector<Episode> episodes = w.probe->episodes();
  REQUIRE(!episodes.empty());
  std::optional<std::size_t> learned_at;
  for (const Episode& e : episodes) {
    if (e.mode == "evaluate" && e.passed && !learned_at) {
      learned_at = e.training_episodes;
    }
  }
  REQUIRE(learned_at);
  INFO("learned after " << *learned_at << " training episodes");
  CHECK(*learned_at <= budget);
  CHECK(episodes.back().mode == "evaluate");
  CHECK(episodes.back().passed);

  // The topics that show the run carried messages while it ran.
  CHECK(w.probe->targets() > 0);
  CHECK(w.probe->trajectories() > episodes.size());
  CHECK(w.probe->trajectory_poses() > 10);
  CHECK(w.probe->markers() > 50);

  // The table is on disk, valid, and counts the training episodes.
  const qrecover::io::LoadedTable loaded = qrecover::io::load_table(table);
  CHECK(loaded.meta.config_name == "optimized");
  CHECK(loaded.meta.training_episodes == *learned_at);
  // The CSV has the simulator's columns and one row per step.
  {
    std::ifstream in(csv);
    std::string header;
    std::getline(in, header);
    CHECK(header == "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track");
    std::size_t rows = 0;
    for (std::string line; std::getline(in, line);) {
      ++rows;
    }
    CHECK(rows > 100 * episodes.size() / 2);
  }

  // A restarted learner resumes: evaluating the saved table drives the path at once (an
  // empty table would not), and further training counts on from the file.
  const std::size_t before = w.probe->episodes().size();
  w.start_learner({"_config:=optimized", "_mode:=evaluate", "_episodes:=1", "_seed:=4",
                   "_qtable_path:=" + table},
                  "learner2.log");
  const std::optional<int> status2 = w.learner.wait_exit(120.0);
  REQUIRE(status2);
  CHECK(*status2 == 0);
  std::vector<Episode> after = w.probe->episodes();
  REQUIRE(after.size() == before + 1);
  CHECK(after[before].mode == "evaluate");
  CHECK(after[before].training_episodes == *learned_at);
  CHECK(after[before].passed);

  // A save killed before its rename leaves a temporary file whose pid is gone: the next trainer
  // removes it under the table's lock and says so.
  const pid_t dead = ::fork();
  if (dead == 0) {
    ::_exit(0);
  }
  REQUIRE(dead > 0);
  REQUIRE(::waitpid(dead, nullptr, 0) == dead);
  const std::filesystem::path stale =
      w.dir.path() / fmt::format(".magni.qtable.tmp.{}.0", static_cast<long>(dead));
  std::ofstream(stale) << "half a table\n";
  w.start_learner({"_config:=optimized", "_episodes:=1", "_eval_every:=0", "_seed:=5",
                   "_qtable_path:=" + table},
                  "learner3.log");
  const std::optional<int> status3 = w.learner.wait_exit(120.0);
  REQUIRE(status3);
  CHECK(*status3 == 0);
  CHECK(!std::filesystem::exists(stale));
  CHECK(w.learner.log_text().find("removed " + stale.string()) != std::string::npos);
  after = w.probe->episodes();
  REQUIRE(after.size() == before + 2);
  CHECK(after[before + 1].mode == "train");
  CHECK(after[before + 1].training_episodes == *learned_at + 1);
  CHECK(qrecover::io::load_table(table).meta.training_episodes == *learned_at + 1);
}

TEST_CASE("nodes: when the fake Magni dies /cmd_vel reads zero within 0.5 s", "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});
  w.start_learner({"_episodes:=100", "_eval_every:=0"});
  REQUIRE(moving_for(*w.probe, 1.0));
  REQUIRE(!w.probe->cmds().back().zero());

  w.fake.signal(SIGKILL);  // odometry, tf and the clock stop at once
  const Clock::time_point died = Clock::now();
  REQUIRE(w.fake.wait_exit(5.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const ZeroAfter z = zero_after(w.probe->cmds(), died);
  REQUIRE(z.first_zero_s);
  INFO("first zero " << *z.first_zero_s << " s after the fake Magni died");
  CHECK(*z.first_zero_s < 0.5);
  CHECK(z.moving_after == 0);
  CHECK(w.probe->cmds().back().zero());
  CHECK(w.learner.running());  // it holds still and waits for the odometry to come back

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
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::vector<Cmd> cmds = w.probe->cmds();
  const ZeroAfter z = zero_after(cmds, interrupted);
  REQUIRE(z.first_zero_s);
  CHECK(z.moving_after == 0);
  CHECK(cmds.back().zero());
  CHECK(w.probe->markers() > 0);
  CHECK(w.probe->targets() > 0);
}

TEST_CASE("nodes: shuttle and operator resets start each episode on a line", "[ros]") {
  World w(/*sim_time=*/true);
  // A damaged Magni: the turn on the spot must close against the bias (the proportional turn
  // it replaced stopped 5 degrees short of the line and turned until its timeout).
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=10"});

  // Shuttle: after each run the robot turns on the spot and drives the line back.
  w.start_learner({"_mode:=train", "_episode_reset:=shuttle", "_episodes:=4", "_eval_every:=0",
                   "_episode_length_m:=2.0"});
  const std::optional<int> status = w.learner.wait_exit(120.0);
  REQUIRE(status);
  CHECK(*status == 0);
  std::vector<Episode> episodes = w.probe->episodes();
  REQUIRE(episodes.size() == 4);
  for (const Episode& e : episodes) {
    CHECK(field(e.json, "end") == "terminated");
    CHECK(std::stod(field(e.json, "progress_m")) >= 2.0);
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
  const auto moving_count = [&] {
    std::size_t n = 0;
    for (const Cmd& c : w.probe->cmds()) {
      n += c.zero() ? 0 : 1;
    }
    return n;
  };
  const std::size_t moved_by_shuttle = moving_count();
  w.start_learner({"_mode:=train", "_episode_reset:=operator", "_episodes:=1", "_eval_every:=0",
                   "_episode_length_m:=1.0"},
                  "learner_operator.log");
  ros::ServiceClient start =
      w.nh->serviceClient<std_srvs::Trigger>("/qrecover_magni_node/start_episode");
  REQUIRE(start.waitForExistence(ros::Duration(20.0)));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  CHECK(w.probe->episodes().size() == 4);
  CHECK(w.learner.running());
  CHECK(moving_count() == moved_by_shuttle);  // held still while waiting for the operator
  std_srvs::Trigger trigger;
  REQUIRE(start.call(trigger));
  CHECK(trigger.response.success);
  const std::optional<int> status2 = w.learner.wait_exit(60.0);
  REQUIRE(status2);
  CHECK(*status2 == 0);
  episodes = w.probe->episodes();
  REQUIRE(episodes.size() == 5);
  CHECK(field(episodes.back().json, "end") == "terminated");
  CHECK(moving_count() > moved_by_shuttle);
}

TEST_CASE("nodes: a damaged table is refused untouched until force_new keeps it as a backup",
          "[ros]") {
  World w(/*sim_time=*/true);
  const std::filesystem::path table = w.dir.path() / "magni.qtable";
  const std::string damaged = "qrecover-qtable 1\nthis is not the rest of a table\n";
  {
    std::ofstream out(table, std::ios::binary);
    out << damaged;
  }
  const auto bytes_of = [](const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  w.start_fake({"_bias_deg_s:=-10", "_time_scale:=5"});

  w.start_learner(
      {"_config:=optimized", "_episodes:=1", "_eval_every:=0", "_qtable_path:=" + table.string()});
  const std::optional<int> refused = w.learner.wait_exit(60.0);
  REQUIRE(refused);
  CHECK(*refused != 0);
  CHECK(w.learner.log_text().find(table.string()) != std::string::npos);  // names the file
  CHECK(bytes_of(table) == damaged);
  CHECK(w.probe->episodes().empty());

  w.start_learner({"_config:=optimized", "_episodes:=1", "_eval_every:=0", "_force_new:=true",
                   "_qtable_path:=" + table.string()},
                  "learner2.log");
  const std::optional<int> forced = w.learner.wait_exit(120.0);
  REQUIRE(forced);
  CHECK(*forced == 0);
  CHECK(bytes_of(table.string() + ".bak") == damaged);
  const qrecover::io::LoadedTable fresh = qrecover::io::load_table(table);
  CHECK(fresh.meta.training_episodes == 1);
}

namespace {
/// The stopped-clock cases: a learner on a shuttle line (no reset service needed) whose only
/// pose source is `source`'s /odom, fresh all the time.
void start_clocked_learner(World& w) {
  w.start_learner(
      {"_episode_reset:=shuttle", "_use_tf:=false", "_episodes:=100", "_eval_every:=0"});
}

}  // namespace

TEST_CASE("nodes: with /use_sim_time and no /clock a fresh pose still gives zero /cmd_vel",
          "[ros]") {
  World w(/*sim_time=*/true);  // and nobody publishes /clock: a roscore left from a sim run
  PoseSource source(*w.nh, /*odom=*/true, /*tf=*/false);
  start_clocked_learner(w);
  REQUIRE(wait_until([&] { return !w.probe->cmds().empty(); }, 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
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
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const ZeroAfter z = zero_after(w.probe->cmds(), frozen);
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

namespace {
std::size_t moving_count(Probe& probe) {
  std::size_t n = 0;
  for (const Cmd& c : probe.cmds()) {
    n += c.zero() ? 0 : 1;
  }
  return n;
}

/// Starts the learner with `args`, expects it to exit non-zero within 20 s without moving the
/// robot, and returns its log.
std::string refused_before_moving(World& w, std::vector<std::string> args, const std::string& log) {
  const std::size_t moved = moving_count(*w.probe);
  w.start_learner(std::move(args), log);
  const std::optional<int> status = w.learner.wait_exit(20.0);
  REQUIRE(status);
  CHECK(*status != 0);
  CHECK(moving_count(*w.probe) == moved);
  return w.learner.log_text();
}
}  // namespace

TEST_CASE("nodes: unwritable outputs stop the learner before the robot moves", "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});
  const std::filesystem::path blocker = w.dir.path() / "a_file";
  std::ofstream(blocker) << "not a folder\n";

  const std::string table_log = refused_before_moving(
      w, {"_qtable_path:=" + (blocker / "magni.qtable").string(), "_episodes:=1"}, "l1.log");
  CHECK(has(table_log, "qtable_path"));
  CHECK(has(table_log, (blocker / "magni.qtable").string()));
  const std::string csv_log = refused_before_moving(
      w, {"_trajectory_csv:=" + (blocker / "run.csv").string(), "_episodes:=1"}, "l2.log");
  CHECK(has(csv_log, "trajectory_csv"));

  // Missing folders (a fresh ~/.ros) are made before the first episode.
  const std::filesystem::path table = w.dir.path() / "new" / "deeper" / "magni.qtable";
  const std::filesystem::path csv = w.dir.path() / "other" / "run.csv";
  w.start_learner({"_qtable_path:=" + table.string(), "_trajectory_csv:=" + csv.string(),
                   "_episodes:=1", "_eval_every:=0", "_episode_length_m:=1.0"},
                  "l3.log");
  const std::optional<int> status = w.learner.wait_exit(60.0);
  REQUIRE(status);
  CHECK(*status == 0);
  CHECK(std::filesystem::is_regular_file(table));
  CHECK(std::filesystem::is_regular_file(csv));
}

TEST_CASE("nodes: a trajectory_csv that is the table's file is refused naming both parameters",
          "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});
  const std::filesystem::path table = w.dir.path() / "magni.qtable";
  const std::string table_param = "/qrecover_magni_node/qtable_path = " + table.string();
  const std::string csv_param = "/qrecover_magni_node/trajectory_csv = ";

  // The same name, before either exists: the CSV would have been saved over the table.
  const std::string same = refused_before_moving(
      w, {"_qtable_path:=" + table.string(), "_trajectory_csv:=" + table.string(), "_episodes:=1"},
      "l1.log");
  CHECK(has(same, csv_param + table.string()));
  CHECK(has(same, table_param));
  CHECK(has(same, "same file"));
  CHECK(!std::filesystem::exists(table));

  // A symbolic link to an existing table is the same file too; the table is left as it was.
  const std::string bytes = "not read: refused before the table is opened\n";
  std::ofstream(table, std::ios::binary) << bytes;
  const std::filesystem::path link = w.dir.path() / "run.csv";
  std::filesystem::create_symlink(table, link);
  const std::string linked = refused_before_moving(
      w, {"_qtable_path:=" + table.string(), "_trajectory_csv:=" + link.string(), "_episodes:=1"},
      "l2.log");
  CHECK(has(linked, csv_param + link.string()));
  CHECK(has(linked, table_param));
  {
    std::ifstream in(table, std::ios::binary);
    CHECK(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()) ==
          bytes);
  }
  CHECK(std::filesystem::is_symlink(link));
}

TEST_CASE("nodes: a trajectory_csv that is a device or a FIFO is refused and stays one", "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});

  // /dev/full cannot be replaced by a regular file (the atomic rename would do that as root).
  const std::string full =
      refused_before_moving(w, {"_trajectory_csv:=/dev/full", "_episodes:=1"}, "l1.log");
  CHECK(has(full, "/qrecover_magni_node/trajectory_csv = /dev/full"));
  CHECK(has(full, "character device"));
  CHECK(std::filesystem::is_character_file("/dev/full"));

  // A FIFO: refused at once, not waited on for a reader.
  const std::filesystem::path fifo = w.dir.path() / "run.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string pipe =
      refused_before_moving(w, {"_trajectory_csv:=" + fifo.string(), "_episodes:=1"}, "l2.log");
  CHECK(has(pipe, "/qrecover_magni_node/trajectory_csv = " + fifo.string()));
  CHECK(has(pipe, "FIFO"));
  CHECK(std::filesystem::is_fifo(fifo));

  // /dev/null is what the user meant: written through, the run ends normally.
  w.start_learner(
      {"_trajectory_csv:=/dev/null", "_episodes:=1", "_eval_every:=0", "_episode_length_m:=1.0"},
      "l3.log");
  const std::optional<int> status = w.learner.wait_exit(60.0);
  REQUIRE(status);
  CHECK(*status == 0);
  CHECK(std::filesystem::is_character_file("/dev/null"));
  CHECK(moving_count(*w.probe) > 0);
}

TEST_CASE(
    "nodes: parameters are read as given (whole numbers and lists) and resuming notes what differs",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});

  const std::string fraction = refused_before_moving(w, {"_episodes:=2.5"}, "l1.log");
  CHECK(has(fraction, "/qrecover_magni_node/episodes = 2.5"));
  CHECK(has(fraction, "whole number"));
  // Not a list: the message says how to give one.
  const std::string not_list = refused_before_moving(w, {"_bin_edges_deg:=5,-5"}, "l2.log");
  CHECK(has(not_list, "bin_edges_deg"));
  CHECK(has(not_list, "_bin_edges_deg:='[-5, 5]'"));

  // A list on the command line arrives as a string, and is read as the list it says.
  const std::filesystem::path table = w.dir.path() / "magni.qtable";
  w.start_learner({"_bin_edges_deg:=[-5,5]", "_qtable_path:=" + table.string(), "_episodes:=1",
                   "_eval_every:=0", "_episode_length_m:=1.0"},
                  "l3.log");
  const std::optional<int> status = w.learner.wait_exit(60.0);
  REQUIRE(status);
  REQUIRE(*status == 0);
  const qrecover::io::LoadedTable loaded = qrecover::io::load_table(table);
  REQUIRE(loaded.meta.bin_edges_rad.size() == 2);
  CHECK(loaded.meta.bin_edges_rad[0] == Approx(qrecover::deg_to_rad(-5.0)));
  CHECK(loaded.meta.bin_edges_rad[1] == Approx(qrecover::deg_to_rad(5.0)));

  // Resuming under other hyperparameters works, and says what differs.
  w.start_learner({"_bin_edges_deg:=[-5, 5]", "_qtable_path:=" + table.string(), "_episodes:=1",
                   "_eval_every:=0", "_episode_length_m:=1.0", "_gamma:=0.3", "_lookahead_m:=0.7",
                   "_recovery_enabled:=false"},
                  "l4.log");
  const std::optional<int> resumed = w.learner.wait_exit(60.0);
  REQUIRE(resumed);
  CHECK(*resumed == 0);
  const std::string notes = w.learner.log_text();
  CHECK(has(notes, "gamma was"));
  CHECK(has(notes, "lookahead_m was"));
  CHECK(has(notes, "recovery_steps was"));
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
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(w.probe->cmds().back().zero());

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

TEST_CASE("nodes: a pose that jumps mid-episode is warned", "[ros]") {
  World w(/*sim_time=*/false);
  PoseSource source(*w.nh, /*odom=*/true, /*tf=*/false);
  start_clocked_learner(w);  // a shuttle line, /odom only
  REQUIRE(moving_for(*w.probe, 0.5));
  source.set_odom({5.0, 2.0, 0.5});  // 4 m away at once: carried back, or the odometry restarted
  CHECK(wait_until([&] { return has(w.learner.log_text(), "the pose jumped 4.00 m"); }, 5.0));
}

namespace {

/// The `latency_s:=X angular_accel_deg_s2:=Y` the latency probe prints for the learner.
struct ProbedBase {
  double latency_s;
  double angular_accel_deg_s2;
};
std::optional<ProbedBase> probed_base(const std::string& log) {
  const std::string key = "configure the learner with latency_s:=";
  const std::string accel_key = " angular_accel_deg_s2:=";
  const std::size_t at = log.find(key);
  const std::size_t accel_at = log.find(accel_key, at);
  if (at == std::string::npos || accel_at == std::string::npos) {
    return std::nullopt;
  }
  return ProbedBase{std::stod(log.substr(at + key.size())),
                    std::stod(log.substr(accel_at + accel_key.size()))};
}

}  // namespace

TEST_CASE(
    "nodes: the latency probe reports the fake Magni's latency_s 0.1 and 0.2 within 25 ms and its "
    "angular acceleration within 20 %",
    "[ros]") {
  World w(/*sim_time=*/false);  // the wall clock, as on the robot
  // The fake Magni's limit under acceleration_limits: 5 rad/s^2, 286 deg/s^2.
  const double magni_accel_deg_s2 = qrecover::rad_to_deg(5.0);
  for (const double latency : {0.1, 0.2}) {
    for (const bool limits : {false, true}) {
      // The 0.2 s robot is also damaged and noisy: the estimate must not depend on the step's
      // size, nor on the bias that acts only while the motors drive.
      std::vector<std::string> fake = {fmt::format("_latency_s:={}", latency),
                                       fmt::format("_acceleration_limits:={}", limits)};
      if (latency == 0.2) {
        fake.insert(fake.end(), {"_bias_deg_s:=-10", "_motor_ratio:=0.9", "_turn_noise_deg_s:=3"});
      }
      w.start_fake(fake);
      const std::string log = fmt::format("probe_{}_{}.log", latency, limits);
      // 1 rad/s: 10 readings on each ramp at 5 rad/s^2, so 3 deg/s of noise moves it little.
      Process probe({"qrecover_latency_probe", "_floor_is_clear:=true", "_steps:=6",
                     "_turn_rate_rad_s:=1.0", "_settle_s:=0.8", "_hold_s:=1.2"},
                    w.dir.path() / log);
      const std::optional<int> status = probe.wait_exit(60.0);
      INFO(probe.log_text());
      REQUIRE(status);
      CHECK(*status == 0);
      const std::optional<ProbedBase> measured = probed_base(probe.log_text());
      REQUIRE(measured);
      const std::string text = probe.log_text();
      const std::size_t line = text.find("qrecover latency probe:");
      std::fprintf(stderr, "fake Magni latency_s %.3f, acceleration_limits %d: %s\n", latency,
                   limits ? 1 : 0, text.substr(line, text.find('\n', line + 1) - line).c_str());
      std::fprintf(stderr, "  %s\n", text.substr(text.find("configure the learner", line)).c_str());
      CHECK(std::fabs(measured->latency_s - latency) <= 0.025);
      if (limits) {
        CHECK(std::fabs(measured->angular_accel_deg_s2 - magni_accel_deg_s2) <=
              0.2 * magni_accel_deg_s2);
      } else {
        // No limit measured (0: the learner's "no limit known"), or far above the Magni's.
        const bool none = measured->angular_accel_deg_s2 == 0.0;
        CHECK((none || measured->angular_accel_deg_s2 > 3.0 * magni_accel_deg_s2));
        CHECK(has(text, "no limit measured") == none);
      }
      CHECK(has(probe.log_text(), "6 of 6 steps measured"));
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const std::vector<Cmd> cmds = w.probe->cmds();
      REQUIRE(!cmds.empty());
      CHECK(cmds.back().zero());
      for (const Cmd& c : cmds) {
        CHECK(c.linear == 0.0);  // it turns on the spot, never drives
      }
    }
  }
}

TEST_CASE("nodes: the latency probe moves only with floor_is_clear and stops on SIGINT", "[ros]") {
  World w(/*sim_time=*/false);
  w.start_fake({});
  {
    Process refused({"qrecover_latency_probe"}, w.dir.path() / "refused.log");
    const std::optional<int> status = refused.wait_exit(20.0);
    REQUIRE(status);
    CHECK(*status == 2);
    CHECK(has(refused.log_text(), "invalid parameter /qrecover_latency_probe/floor_is_clear"));
    CHECK(has(refused.log_text(), "_floor_is_clear:=true"));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CHECK(w.probe->cmds().empty());  // not even a zero: it never advertised /cmd_vel

  Process probe({"qrecover_latency_probe", "_floor_is_clear:=true", "_settle_s:=0.3"},
                w.dir.path() / "interrupted.log");
  REQUIRE(wait_until(
      [&] {
        const auto cmds = w.probe->cmds();
        return !cmds.empty() && !cmds.back().zero();
      },
      20.0));
  const Clock::time_point interrupted = Clock::now();
  probe.signal(SIGINT);
  const std::optional<int> status = probe.wait_exit(10.0);
  REQUIRE(status);
  CHECK(*status == 130);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::vector<Cmd> cmds = w.probe->cmds();
  const ZeroAfter z = zero_after(cmds, interrupted);
  REQUIRE(z.first_zero_s);
  CHECK(*z.first_zero_s < 0.1);
  CHECK(z.moving_after == 0);
  CHECK(cmds.back().zero());
}

TEST_CASE(
    "nodes: best as the default learns against a fake Magni with latency and noise and a motor "
    "ratio within 10 training episodes",
    "[ros]") {
  World w(/*sim_time=*/true);
  const std::string table = (w.dir.path() / "best.qtable").string();
  // The simulator's realistic Magni (docs/magni.md, "Then: learn with best"), x5 as above.
  w.start_fake({"_latency_s:=0.2", "_turn_noise_deg_s:=3", "_motor_ratio:=0.9", "_bias_deg_s:=-10",
                "_acceleration_limits:=true", "_pose_noise_m:=0.005", "_time_scale:=5"});
  const std::size_t budget = 10;
  w.start_learner({"_latency_s:=0.2", "_episodes:=" + std::to_string(budget),
                   "_stop_when_passed:=true", "_qtable_path:=" + table});
  const std::optional<int> status = w.learner.wait_exit(240.0);
  REQUIRE(status);
  CHECK(*status == 0);
  const std::vector<Episode> episodes = w.probe->episodes();
  REQUIRE(!episodes.empty());
  std::optional<std::size_t> learned_at;
  for (const Episode& e : episodes) {
    CHECK(field(e.json, "config") == "best");
    if (e.mode == "evaluate" && e.passed && !learned_at) {
      learned_at = e.training_episodes;
    }
  }
  REQUIRE(learned_at);
  std::fprintf(stderr, "best learned after %zu training episodes\n", *learned_at);
  CHECK(*learned_at <= budget);
  const qrecover::io::LoadedTable loaded = qrecover::io::load_table(table);
  CHECK(loaded.meta.config_name == "best");
  const auto& h = loaded.meta.hyperparameters;
  CHECK(std::find(h.begin(), h.end(), std::pair<std::string, std::string>("latency_s", "0.2")) !=
        h.end());
  CHECK(has(w.learner.log_text(), "latency 0.200 s"));
}

TEST_CASE("nodes: the learner fields qrecover-sim sets are parameters and are checked naming them",
          "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake({"_time_scale:=10"});

  // best learns with the visit-count rate: a constant alpha would do nothing.
  const std::string other_rate = refused_before_moving(w, {"_alpha:=0.3"}, "p1.log");
  CHECK(has(other_rate, "/qrecover_magni_node/alpha = 0.3"));
  CHECK(has(other_rate, "/qrecover_magni_node/rate is visit-count (set it to constant too)"));
  const std::string epsilon =
      refused_before_moving(w, {"_epsilon_start:=0.2", "_epsilon_min:=0.5"}, "p2.log");
  CHECK(has(epsilon, "/qrecover_magni_node/epsilon_min = 0.5"));
  CHECK(has(epsilon, "must be <= /qrecover_magni_node/epsilon_start (0.2)"));
  const std::string kind = refused_before_moving(w, {"_explorer:=greedy"}, "p3.log");
  CHECK(has(kind, "/qrecover_magni_node/explorer = greedy"));
  CHECK(has(kind, "count-bonus"));
  const std::string late = refused_before_moving(w, {"_latency_s:=1.6"}, "p4.log");
  CHECK(has(late, "/qrecover_magni_node/latency_s = 1.6"));
  CHECK(has(late, "control_period_s"));

  // Unset, best assumes 0.2 s and says so; given, each field reaches the saved table.
  const std::filesystem::path assumed = w.dir.path() / "assumed.qtable";
  w.start_learner({"_qtable_path:=" + assumed.string(), "_episodes:=1", "_eval_every:=0",
                   "_episode_length_m:=1.0"},
                  "p5.log");
  REQUIRE(w.learner.wait_exit(60.0) == std::optional<int>(0));
  CHECK(has(w.learner.log_text(), "/qrecover_magni_node/latency_s is not set: assuming 0.2 s"));
  const auto hyper = [](const std::filesystem::path& file, const std::string& key) {
    for (const auto& [k, v] : qrecover::io::load_table(file.string()).meta.hyperparameters) {
      if (k == key) {
        return v;
      }
    }
    return std::string("(none)");
  };
  CHECK(hyper(assumed, "latency_s") == "0.2");
  // ... and the Magni controller's acceleration limits, saying so.
  CHECK(has(w.learner.log_text(),
            "angular_accel_deg_s2 is not set: assuming the Magni controller's"));
  CHECK(hyper(assumed, "linear_accel_m_s2") == "1.1");
  CHECK(std::stod(hyper(assumed, "angular_accel_deg_s2")) == Approx(286.4789));

  const std::filesystem::path table = w.dir.path() / "given.qtable";
  w.start_learner(
      {"_config:=basic", "_explorer:=count-bonus", "_count_bonus:=2", "_rate:=constant",
       "_alpha:=0.3", "_reward:=combined-angle", "_reward_scale_deg:=4", "_latency_s:=0.1",
       "_predict_state:=true", "_exploit_tried_only:=true", "_greedy_after_passes:=2",
       "_angular_accel_deg_s2:=200", "_qtable_path:=" + table.string(), "_episodes:=1",
       "_eval_every:=0", "_episode_length_m:=1.0"},
      "p6.log");
  REQUIRE(w.learner.wait_exit(60.0) == std::optional<int>(0));
  CHECK(!has(w.learner.log_text(), "latency_s is not set"));
  // One limit given (as the probe measures it): the other is still assumed.
  CHECK(!has(w.learner.log_text(), "angular_accel_deg_s2 is not set"));
  CHECK(has(w.learner.log_text(), "linear_accel_m_s2 is not set: assuming"));
  CHECK(hyper(table, "angular_accel_deg_s2") == "200");
  CHECK(hyper(table, "linear_accel_m_s2") == "1.1");
  CHECK(hyper(table, "explorer") == "count-bonus");
  CHECK(hyper(table, "rate") == "constant");
  CHECK(hyper(table, "alpha") == "0.3");
  CHECK(hyper(table, "reward") == "combined-angle");
  CHECK(hyper(table, "reward_scale_deg") == "4");
  CHECK(hyper(table, "latency_s") == "0.1");
  CHECK(hyper(table, "predict_state") == "on");
  CHECK(hyper(table, "delay_reward") == "off");
  CHECK(hyper(table, "exploit_tried_only") == "on");
  CHECK(hyper(table, "greedy_after_passes") == "2");
}

namespace {
/// A number field of the learner's episode JSON (NaN when absent).
double number_field(const std::string& json, const std::string& key) {
  const std::string text = field(json, key);
  return text.empty() || text == "null" ? std::nan("") : std::stod(text);
}
}  // namespace

TEST_CASE("nodes: the fake Magni's damage change is refused without its trigger or its damage",
          "[ros]") {
  World w(/*sim_time=*/true);
  const auto refused = [&](std::vector<std::string> args, const std::string& log) {
    w.start_fake(std::move(args), log);
    const std::optional<int> status = w.fake.wait_exit(20.0);
    CHECK(status == std::optional<int>(2));
    return w.fake.log_text();
  };
  const std::string no_damage = refused({"_change_after_m:=5"}, "f1.log");
  CHECK(has(no_damage, "/qrecover_fake_magni/change_after_m = 5"));
  CHECK(has(no_damage,
            "needs /qrecover_fake_magni/bias_after_deg_s or "
            "/qrecover_fake_magni/motor_ratio_after"));
  ros::param::del("/qrecover_fake_magni");
  const std::string no_trigger = refused({"_motor_ratio_after:=0.8"}, "f2.log");
  CHECK(has(no_trigger, "/qrecover_fake_magni/motor_ratio_after = 0.8"));
  CHECK(has(no_trigger, "needs /qrecover_fake_magni/change_after_m"));
  ros::param::del("/qrecover_fake_magni");
  const std::string range = refused({"_change_after_m:=5", "_bias_after_deg_s:=500"}, "f3.log");
  CHECK(has(range, "/qrecover_fake_magni/bias_after_deg_s = 500"));
  ros::param::del("/qrecover_fake_magni");
  const std::string zero = refused({"_change_after_m:=0", "_bias_after_deg_s:=5"}, "f4.log");
  CHECK(has(zero, "/qrecover_fake_magni/change_after_m = 0"));
}

TEST_CASE(
    "nodes: best re-adapts when the fake Magni's bias changes sign (a detection after the change "
    "and "
    "a pass again within 6 training episodes)",
    "[ros]") {
  World w(/*sim_time=*/true);
  // The damage changes in the 6th or 7th episode (4 m each), after best has learnt -10 deg/s.
  const double change_after_m = 30.0;
  w.start_fake({"_latency_s:=0.2", "_bias_deg_s:=-10", "_change_after_m:=30",
                "_bias_after_deg_s:=10", "_time_scale:=5"});
  w.start_learner({"_latency_s:=0.2", "_episodes:=20", "_seed:=1"});
  // The node counts what it drove in its episodes; the fake also counts the coasting after each
  // (the latency): up to ~0.1 m an episode. Episodes more than this far from the change are
  // before or after it.
  const double margin_m = 1.5;
  struct Readapted {
    std::size_t trained_before = 0;  ///< training episodes that ended before the change
    std::optional<std::size_t> learned_before, passed_after;
  };
  const auto readapted = [&] {
    Readapted r;
    double previous_end_m = 0.0;
    for (const Episode& e : w.probe->episodes()) {
      const double end_m = number_field(e.json, "driven_m");
      const bool before = end_m < change_after_m - margin_m;
      const bool after = previous_end_m > change_after_m + margin_m;
      previous_end_m = end_m;
      if (before && e.mode == "train") {
        r.trained_before = e.training_episodes;
      }
      if (e.mode == "evaluate" && e.passed) {
        if (before && !r.learned_before) {
          r.learned_before = e.training_episodes;
        } else if (after && !r.passed_after) {
          r.passed_after = e.training_episodes - r.trained_before;
        }
      }
    }
    return r;
  };
  // The node would train on to its budget: stopped once it has passed after the change.
  wait_until([&] { return readapted().passed_after.has_value() || !w.learner.running(); }, 200.0);
  w.learner.signal(SIGINT);
  REQUIRE(w.learner.wait_exit(30.0) == std::optional<int>(0));
  const Readapted r = readapted();
  REQUIRE(r.learned_before);
  w.fake.stop();  // flushes its log
  CHECK(has(w.fake.log_text(), "qrecover_fake_magni: damage changed after 30."));

  std::optional<double> detected_m;
  std::size_t false_alarms = 0;
  for (const Episode& e : w.probe->episodes()) {
    const double at_m = number_field(e.json, "change_detected_driven_m");
    if (!std::isnan(at_m) && at_m < change_after_m - margin_m) {
      ++false_alarms;
    } else if (!std::isnan(at_m) && !detected_m) {
      detected_m = at_m;
    }
  }
  REQUIRE(detected_m);
  CHECK(has(w.learner.log_text(), "damage change detected in training episode "));
  std::fprintf(stderr,
               "best learned after %zu training episodes; the change came after %zu, was detected "
               "%.2f m after it (%zu false alarms before) and an evaluation passed again %s\n",
               *r.learned_before, r.trained_before, *detected_m - change_after_m, false_alarms,
               r.passed_after ? fmt::format("after {} training episodes", *r.passed_after).c_str()
                              : "never");
  CHECK(*detected_m - change_after_m < 8.0);  // within two episodes
  REQUIRE(r.passed_after);
  CHECK(*r.passed_after <= 6);
}
