// What the node tests share: the learner and the fake Magni started by name over a private
// master (World), a probe of the learner's topics, and the checks several cases make on what
// /cmd_vel carried. Include only from C++17 test files (ROS message headers).
#pragma once

#include "qrecover_ros_test/harness.hpp"
#include "qrecover_ros_test/listener.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace qrecover_ros_test {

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

/// A field of the learner's episode JSON as text ("" when absent): strings unquoted, the rest
/// as JSON writes them.
inline std::string field(const std::string& json, const std::string& key) {
  const nlohmann::json doc = nlohmann::json::parse(json);
  const auto it = doc.find(key);
  if (it == doc.end()) {
    return {};
  }
  return it->is_string() ? it->get<std::string>() : it->dump();
}

inline bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Watches the learner's topics on its own queue and thread.
class Probe {
public:
  explicit Probe(ros::NodeHandle& nh) {
    cmd_ = listener_.subscribe<geometry_msgs::Twist>(nh, "cmd_vel", this, &Probe::on_cmd);
    episode_ =
        listener_.subscribe<std_msgs::String>(nh, "qrecover/episode", this, &Probe::on_episode);
    trajectory_ =
        listener_.subscribe<nav_msgs::Path>(nh, "qrecover/trajectory", this, &Probe::on_trajectory);
    target_ =
        listener_.subscribe<nav_msgs::Path>(nh, "qrecover/target_path", this, &Probe::on_target);
    markers_ = listener_.subscribe<visualization_msgs::MarkerArray>(nh, "qrecover/markers", this,
                                                                    &Probe::on_markers);
    listener_.start();
  }
  ~Probe() { listener_.stop(); }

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
  /// Each target published: its pose count and its first and last points.
  struct Target {
    std::size_t poses = 0;
    double first_x = 0.0, first_y = 0.0, last_x = 0.0, last_y = 0.0;
  };
  std::vector<Target> target_shapes() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return target_shapes_;
  }

private:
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
  /// Both path topics are latched: a message published while the connection is being made can
  /// arrive twice (as the latched one and as itself). Its stamp tells the copy.
  static bool repeated(const nav_msgs::Path& m, ros::Time& last_stamp) {
    const bool same = m.header.stamp == last_stamp;
    last_stamp = m.header.stamp;
    return same;
  }
  void on_trajectory(const nav_msgs::Path::ConstPtr& m) {
    if (m->poses.size() == 1) {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (repeated(*m, last_start_stamp_)) {
        return;
      }
      start_yaws_.push_back(yaw_of(m->poses.front()));
    }
    ++trajectories_;
    trajectory_poses_ = std::max<std::size_t>(trajectory_poses_.load(), m->poses.size());
  }
  void on_target(const nav_msgs::Path::ConstPtr& m) {
    if (m->poses.empty()) {
      return;
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    if (repeated(*m, last_target_stamp_)) {
      return;
    }
    target_headings_.push_back(yaw_of(m->poses.front()));
    const geometry_msgs::Point& first = m->poses.front().pose.position;
    const geometry_msgs::Point& last = m->poses.back().pose.position;
    target_shapes_.push_back({m->poses.size(), first.x, first.y, last.x, last.y});
    ++targets_;
  }
  void on_markers(const visualization_msgs::MarkerArray::ConstPtr& m) {
    markers_seen_ += m->markers.empty() ? 0 : 1;
  }

  Listener listener_;
  ros::Subscriber cmd_, episode_, trajectory_, target_, markers_;
  std::mutex mutex_;
  std::vector<Cmd> cmds_;
  std::vector<Episode> episodes_;
  std::vector<double> target_headings_;
  std::vector<Target> target_shapes_;
  std::vector<double> start_yaws_;
  ros::Time last_start_stamp_;
  ros::Time last_target_stamp_;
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
    std::fprintf(stderr, "--- node logs (tail) ---\n%s\n", tail(logs(), 9000).c_str());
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
    if (!learner.log().empty()) {  // a failure may lie in an earlier run: keep its log's tail
      learner.stop();
      earlier_learners += tail(learner.log_text(), 3000) + "\n";
    }
    learner = Process(args, dir.path() / log);
  }
  std::string logs() {
    return "fake:\n" + fake.log_text() + "\nearlier learners:\n" + earlier_learners +
           "\nlearner:\n" + learner.log_text();
  }
  static std::string tail(const std::string& text, std::size_t most) {
    return text.substr(text.size() > most ? text.size() - most : 0);
  }

  TempDir dir;
  RosMaster master;
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<Probe> probe;
  Process fake;
  Process learner;
  std::string earlier_learners;
};

/// roslaunch of one of the package's launch files over the World's master, as an owner runs it:
/// the package found through a minimal catkin prefix of this build's nodes (as launch_test.sh).
inline Process roslaunch(World& w, const std::string& file, std::vector<std::string> args,
                         const std::string& log) {
  const std::filesystem::path package = QRECOVER_MAGNI_PACKAGE_DIR;
  const std::filesystem::path prefix = w.dir.path() / "prefix";
  const std::filesystem::path lib = prefix / "lib" / "qrecover_magni";
  if (!std::filesystem::exists(lib)) {
    std::filesystem::create_directories(lib);
    std::ofstream(prefix / ".catkin").flush();
    for (const char* node :
         {"qrecover_magni_node", "qrecover_fake_magni", "qrecover_latency_probe"}) {
      std::filesystem::create_symlink(std::filesystem::path(QRECOVER_MAGNI_BIN_DIR) / node,
                                      lib / node);
    }
  }
  ::setenv("ROS_PACKAGE_PATH", package.parent_path().c_str(), 1);
  ::setenv("CMAKE_PREFIX_PATH", prefix.c_str(), 1);
  ros::param::del("/qrecover_magni_node");
  args.insert(args.begin(), {"roslaunch", "qrecover_magni", file});
  return Process(std::move(args), w.dir.path() / log);
}

/// The training episodes before the first passing evaluation, if one passed.
inline std::optional<std::size_t> learned_after(const std::vector<Episode>& episodes) {
  for (const Episode& e : episodes) {
    if (e.mode == "evaluate" && e.passed) {
      return e.training_episodes;
    }
  }
  return std::nullopt;
}

/// Waits up to `wait_s` for the learner to exit 0 and returns its episodes, checking that an
/// evaluation passed after at most `budget` training episodes (printed with `what`).
inline std::vector<Episode> require_learned_within(World& w, std::size_t budget, double wait_s,
                                                   const std::string& what) {
  const std::optional<int> status = w.learner.wait_exit(wait_s);
  REQUIRE(status);
  CHECK(*status == 0);
  std::vector<Episode> episodes = w.probe->episodes();
  REQUIRE(!episodes.empty());
  const std::optional<std::size_t> learned_at = learned_after(episodes);
  REQUIRE(learned_at);
  std::fprintf(stderr, "%s: learned after %zu training episodes\n", what.c_str(), *learned_at);
  CHECK(*learned_at <= budget);
  return episodes;
}

/// Seconds from `t0` to the first zero command after it, and whether anything moved later.
struct ZeroAfter {
  std::optional<double> first_zero_s;
  std::size_t moving_after = 0;
};
inline ZeroAfter zero_after(const std::vector<Cmd>& cmds, Clock::time_point t0) {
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

inline bool moving_for(Probe& probe, double seconds) {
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

/// What /cmd_vel carried from `t0` on, once a zero has come (waited for up to 10 s) and
/// `watch_s` more have passed to see whether anything moved after it. Waiting for the zero
/// rather than sleeping a fixed time: a late message cannot fail the checks that follow.
inline ZeroAfter zero_after_waiting(Probe& probe, Clock::time_point t0, double watch_s) {
  wait_until([&] { return zero_after(probe.cmds(), t0).first_zero_s.has_value(); }, 10.0);
  std::this_thread::sleep_for(std::chrono::duration<double>(watch_s));
  return zero_after(probe.cmds(), t0);
}

/// Whether the last /cmd_vel is (or, within 10 s, becomes) zero: for a sender that has exited,
/// whose last messages may still be on their way.
inline bool last_command_zero(Probe& probe) {
  return wait_until(
      [&] {
        const std::vector<Cmd> cmds = probe.cmds();
        return !cmds.empty() && cmds.back().zero();
      },
      10.0);
}

/// Measured at the base: stops the fake Magni (SIGINT) and reads, in its log, whether the last
/// /cmd_vel it received was zero.
inline bool base_last_received_zero(World& w) {
  w.fake.signal(SIGINT);
  REQUIRE(w.fake.wait_exit(10.0));
  return has(w.fake.log_text(), "the last cmd_vel received: linear 0 m/s, angular 0 rad/s");
}

inline std::size_t moving_count(Probe& probe) {
  std::size_t n = 0;
  for (const Cmd& c : probe.cmds()) {
    n += c.zero() ? 0 : 1;
  }
  return n;
}

/// Starts the learner with `args`, expects it to exit non-zero within 20 s without moving the
/// robot, and returns its log.
inline std::string refused_before_moving(World& w, std::vector<std::string> args,
                                         const std::string& log) {
  const std::size_t moved = moving_count(*w.probe);
  w.start_learner(std::move(args), log);
  const std::optional<int> status = w.learner.wait_exit(20.0);
  REQUIRE(status);
  CHECK(*status != 0);
  CHECK(moving_count(*w.probe) == moved);
  return w.learner.log_text();
}

/// The stopped-clock and pose cases: a learner on a shuttle line (no reset service needed)
/// whose only pose source is the test's /odom.
inline void start_clocked_learner(World& w) {
  w.start_learner(
      {"_episode_reset:=shuttle", "_use_tf:=false", "_episodes:=100", "_eval_every:=0"});
}

/// The whole content of `file` ("" when it cannot be read).
inline std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A number field of the learner's episode JSON (NaN when absent).
inline double number_field(const std::string& json, const std::string& key) {
  const std::string text = field(json, key);
  return text.empty() || text == "null" ? std::nan("") : std::stod(text);
}

}  // namespace qrecover_ros_test
