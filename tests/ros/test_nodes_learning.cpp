// The learner node learning against the fake Magni node, over a real rosmaster: it learns and
// saves its table and a restarted learner resumes from it; best learns with latency and noise;
// best re-adapts when the damage changes. One test case per process (ctest runs each alone,
// inside a private network namespace).
#include "qrecover_ros_test/nodes_world.hpp"

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <qrecover/io/table_file.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

using namespace qrecover_ros_test;

TEST_CASE("nodes: the learner learns against a biased fake Magni and a restarted one resumes",
          "[ros]") {
  World w(/*sim_time=*/true);
  const std::string table = (w.dir.path() / "magni.qtable").string();
  const std::string csv = (w.dir.path() / "run.csv").string();
  // x5: fast, yet leaves the learner slack on a loaded CI machine.
  // No latency and no acceleration limits (the fake's defaults are the Magni's).
  w.start_fake(
      {"_bias_deg_s:=-10", "_time_scale:=5", "_latency_s:=0", "_acceleration_limits:=false"});
  // best, told the fake has no latency. Simulated (10000 seeds, an evaluation every 2; docs/
  // magni_tests.md, "Tests") every seed passes its first evaluation, also with 0.05 s of latency it
  // is not told (ROS scheduling); with 0.1 s (20 ms of wall time at x5), 98 % the first and all the
  // second. 12 training episodes leave chance no way to fail. (optimized, which this test used
  // before, needed up to 8 here and forgets in 2-14 % of the seeds.)
  const std::size_t budget = 12;
  w.start_learner({"_config:=best", "_latency_s:=0", "_episodes:=" + std::to_string(budget),
                   "_eval_every:=2", "_stop_when_passed:=true", "_seed:=3",
                   "_qtable_path:=" + table, "_trajectory_csv:=" + csv});
  const std::vector<Episode> episodes = require_learned_within(w, budget, 240.0, "best");
  const std::optional<std::size_t> learned_at = learned_after(episodes);
  CHECK(episodes.back().mode == "evaluate");  // stop_when_passed: the passing one is the last
  CHECK(episodes.back().passed);
  // Each episode line says how far the robot left the path (docs/metrics.md).
  CHECK(has(w.learner.log_text(), " mm, max |cross-track| "));

  // The topics that show the run carried messages while it ran.
  CHECK(w.probe->targets() > 0);
  CHECK(w.probe->trajectories() > episodes.size());
  CHECK(w.probe->trajectory_poses() > 10);
  CHECK(w.probe->markers() > 50);

  // The table is on disk, valid, and counts the training episodes.
  const qrecover::io::LoadedTable saved = qrecover::io::load_table(table);
  CHECK(saved.meta.config_name == "best");
  CHECK(saved.meta.training_episodes == *learned_at);
  // The CSV has the simulator's columns and one row per step.
  {
    std::ifstream in(csv);
    std::string header;
    std::getline(in, header);
    CHECK(header == "episode,mode,step,t,x,y,yaw,state,action,reward,cross_track,guarded,shielded");
    std::size_t rows = 0;
    for (std::string line; std::getline(in, line);) {
      ++rows;
    }
    CHECK(rows > 100 * episodes.size() / 2);
  }

  // A restarted learner resumes. What resuming guarantees is asserted, not whether a greedy run
  // on a robot that ROS schedules passes: an evaluation reports the saved count and leaves the
  // table byte for byte, and further training counts on from the file's values.
  const std::string saved_bytes = bytes_of(table);
  const std::size_t before = w.probe->episodes().size();
  w.start_learner({"_config:=best", "_latency_s:=0", "_mode:=evaluate", "_episodes:=1", "_seed:=4",
                   "_qtable_path:=" + table},
                  "learner2.log");
  const std::optional<int> status2 = w.learner.wait_exit(120.0);
  REQUIRE(status2);
  CHECK(*status2 == 0);
  std::vector<Episode> after = w.probe->episodes();
  REQUIRE(after.size() == before + 1);
  CHECK(after[before].mode == "evaluate");
  CHECK(after[before].training_episodes == *learned_at);
  CHECK(bytes_of(table) == saved_bytes);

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
  // Change detection off: a (false) detection re-opens learning, which scales the visit counts.
  w.start_learner({"_config:=best", "_latency_s:=0", "_detect_change:=off", "_episodes:=1",
                   "_eval_every:=0", "_seed:=5", "_qtable_path:=" + table},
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
  const qrecover::io::LoadedTable resumed = qrecover::io::load_table(table);
  CHECK(resumed.meta.training_episodes == *learned_at + 1);
  // Learning went on from the saved table: no visit count fell (a fresh table would have lost
  // them), the episode added some, and every pair it did not learn from kept its value exactly.
  REQUIRE(resumed.table.states() == saved.table.states());
  REQUIRE(resumed.table.actions() == saved.table.actions());
  std::size_t fewer_visits = 0;
  std::size_t moved_untouched = 0;
  for (std::size_t s = 0; s < saved.table.states(); ++s) {
    for (std::size_t a = 0; a < saved.table.actions(); ++a) {
      fewer_visits += resumed.table.visits(s, a) < saved.table.visits(s, a) ? 1 : 0;
      moved_untouched += resumed.table.visits(s, a) == saved.table.visits(s, a) &&
                                 resumed.table.value(s, a) != saved.table.value(s, a)
                             ? 1
                             : 0;
    }
  }
  CHECK(saved.table.total_visits() > 0);
  CHECK(fewer_visits == 0);
  CHECK(moved_untouched == 0);
  CHECK(resumed.table.total_visits() > saved.table.total_visits());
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
  // Simulated with these settings (10000 seeds, an evaluation every 2; docs/magni_tests.md,
  // "Tests") every seed learns within 6 training episodes, and within 10 with 0.1 s more latency
  // than the learner is told (ROS scheduling).
  const std::size_t budget = 10;
  w.start_learner({"_latency_s:=0.2", "_episodes:=" + std::to_string(budget),
                   "_stop_when_passed:=true", "_qtable_path:=" + table});
  const std::vector<Episode> episodes =
      require_learned_within(w, budget, 240.0, "best as the default");
  for (const Episode& e : episodes) {
    CHECK(field(e.json, "config") == "best");
  }
  // best's default lane (5 cm) in its first run. Simulated (1000 seeds, docs/results.md) the
  // largest is 64 mm with the latency told, 80 mm with 0.05 s more, 117 mm with 0.1 s more (ROS
  // scheduling at x5); without the lane the first run's median is over 200 mm.
  const double first_max_m = number_field(episodes.front().json, "max_abs_cross_track_m");
  std::fprintf(stderr, "first episode (%s): max |cross-track| %.1f mm\n",
               episodes.front().mode.c_str(), 1000.0 * first_max_m);
  CHECK(episodes.front().mode == "train");
  CHECK(first_max_m < 0.12);
  const qrecover::io::LoadedTable loaded = qrecover::io::load_table(table);
  CHECK(loaded.meta.config_name == "best");
  const auto& h = loaded.meta.hyperparameters;
  CHECK(std::find(h.begin(), h.end(), std::pair<std::string, std::string>("latency_s", "0.2")) !=
        h.end());
  CHECK(has(w.learner.log_text(), "latency 0.200 s"));
}

TEST_CASE(
    "nodes: best told 0.2 s of latency by a fake Magni with none warns that its lane fitted "
    "another and names latency_s",
    "[ros]") {
  World w(/*sim_time=*/true);
  w.start_fake(
      {"_bias_deg_s:=-10", "_time_scale:=5", "_latency_s:=0", "_acceleration_limits:=false"});
  // A period too much: the told model misses every change of command by a period, so its damage
  // samples scatter far more than the damage can (the simulator's seeds switch in the first
  // episode, simulator_cli.lane_latency); two episodes leave ROS scheduling no way to hide it.
  w.start_learner({"_config:=best", "_latency_s:=0.2", "_episodes:=2", "_eval_every:=0"});
  const std::optional<int> status = w.learner.wait_exit(120.0);
  REQUIRE(status);
  CHECK(*status == 0);
  const std::string log = w.learner.log_text();
  CHECK(has(log, "the lane fits the commands to a latency of "));
  CHECK(has(log, ", not the 0.200 s it was told"));
  CHECK(has(log, "set ~latency_s"));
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
  std::optional<double> last_false_alarm_m;
  std::size_t false_alarms = 0;
  for (const Episode& e : w.probe->episodes()) {
    const double at_m = number_field(e.json, "change_detected_driven_m");
    if (!std::isnan(at_m) && at_m < change_after_m - margin_m) {
      ++false_alarms;
      last_false_alarm_m = at_m;
    } else if (!std::isnan(at_m) && !detected_m) {
      detected_m = at_m;
    }
  }
  std::fprintf(
      stderr,
      "best learned after %zu training episodes; the change came after %zu, was detected "
      "%s (%zu false alarms before) and an evaluation passed again %s\n",
      *r.learned_before, r.trained_before,
      detected_m ? fmt::format("{:.2f} m after it", *detected_m - change_after_m).c_str() : "never",
      false_alarms,
      r.passed_after ? fmt::format("after {} training episodes", *r.passed_after).c_str()
                     : "never");
  // Simulated with these settings (10000 seeds, docs/magni_tests.md "Tests"), best passes again
  // within 6 training episodes after the change in every seed.
  REQUIRE(r.passed_after);
  CHECK(*r.passed_after <= 6);
  // A detection re-opens learning and restarts the detector, which needs a full window (100
  // learnt steps, about one training episode) to learn its level again: a false alarm that close
  // before the change can hide it. In the simulator every missed detection (9 of 1500 seeds)
  // followed a false alarm in the last training episode before the change; with none there,
  // every seed detected the change in the first training episode after it.
  const bool detector_restarted = last_false_alarm_m && change_after_m - *last_false_alarm_m < 8.0;
  if (!detector_restarted) {
    REQUIRE(detected_m);
    CHECK(has(w.learner.log_text(), "damage change detected in training episode "));
    CHECK(*detected_m - change_after_m < 8.0);  // within two episodes
  }
}
