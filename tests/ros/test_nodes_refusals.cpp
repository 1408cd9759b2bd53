// What the learner node and the fake Magni refuse before the robot moves, over a real
// rosmaster: damaged tables, unwritable or unsafe output files, parameters out of their type or
// range. One test case per process (ctest runs each alone, inside a private network namespace).
#include "qrecover_ros_test/nodes_world.hpp"

#include <catch2/catch.hpp>

#include <qrecover/geometry/angles.hpp>
#include <qrecover/io/table_file.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

using namespace qrecover_ros_test;

TEST_CASE("nodes: a damaged table is refused untouched until force_new keeps it as a backup",
          "[ros]") {
  World w(/*sim_time=*/true);
  const std::filesystem::path table = w.dir.path() / "magni.qtable";
  const std::string damaged = "qrecover-qtable 1\nthis is not the rest of a table\n";
  {
    std::ofstream out(table, std::ios::binary);
    out << damaged;
  }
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
  CHECK(bytes_of(table) == bytes);
  CHECK(std::filesystem::is_symlink(link));

  // The backup ~force_new would keep: the CSV would be written over the old table.
  const std::filesystem::path backup = table.string() + ".bak";
  const std::string over_backup =
      refused_before_moving(w,
                            {"_qtable_path:=" + table.string(), "_force_new:=true",
                             "_trajectory_csv:=" + backup.string(), "_episodes:=1"},
                            "l3.log");
  CHECK(has(over_backup, csv_param + backup.string()));
  CHECK(has(over_backup,
            "same file as ~force_new's backup of parameter "
            "/qrecover_magni_node/qtable_path = " +
                backup.string()));
  CHECK(bytes_of(table) == bytes);
  CHECK(!std::filesystem::exists(backup));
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
    "nodes: parameters are read as given (whole numbers and lists) and resuming notes what "
    "differs or refuses another speed naming what to set",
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

  // Another speed is another table: refused untouched, saying which parameter settles it.
  const std::string saved = bytes_of(table);
  const std::string other_speed = refused_before_moving(
      w, {"_bin_edges_deg:=[-5, 5]", "_qtable_path:=" + table.string(), "_speed:=0.1"}, "l5.log");
  CHECK(has(other_speed, "the table was learnt at 0.2 m/s, the running config drives at 0.1 m/s"));
  CHECK(has(other_speed,
            "To go on with this table set /qrecover_magni_node/speed to 0.2 "
            "(speed:=0.2), or set /qrecover_magni_node/use_other_speed to true to use it at "
            "0.1 m/s; to learn at 0.1 m/s give that speed its own table "
            "(another /qrecover_magni_node/qtable_path) or set "
            "/qrecover_magni_node/force_new to true to start this file afresh (the "
            "old table kept as " +
                table.string() + ".bak)"));
  CHECK(bytes_of(table) == saved);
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
  CHECK(has(w.learner.log_text(), "/qrecover_magni_node/latency_s is not set: assuming 0.2 s,"));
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
  CHECK(has(w.learner.log_text(), "angular_accel_deg_s2 is not set: assuming 286.5 deg/s^2"));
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

TEST_CASE(
    "nodes: the fake Magni's damage change is refused without its trigger or its damage and its "
    "localizer without its rate or in its odometry's frame",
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
  ros::param::del("/qrecover_fake_magni");
  const std::string no_rate = refused({"_localization_noise_m:=0.05"}, "f5.log");
  CHECK(has(no_rate, "/qrecover_fake_magni/localization_noise_m = 0.05"));
  CHECK(has(no_rate, "needs /qrecover_fake_magni/localization_hz above 0"));
  ros::param::del("/qrecover_fake_magni");
  const std::string no_stop = refused({"_localization_stop_after_m:=2"}, "f6.log");
  CHECK(has(no_stop, "localization_stop_after_m = 2"));
  ros::param::del("/qrecover_fake_magni");
  const std::string same_frame = refused({"_localization_hz:=5", "_map_frame:=odom"}, "f7.log");
  CHECK(has(same_frame, "/qrecover_fake_magni/map_frame = odom"));
  CHECK(has(same_frame, "must be a frame other than odom_frame (odom)"));
}
