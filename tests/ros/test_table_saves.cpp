// When the learner node writes its table (io::LearnerStore, the rule qrecover-sim train keeps):
// in train mode after every episode, evaluations included, since an evaluation moves the learned
// trim the file holds; in evaluate mode never. Each save renames a new file over the table, so
// the renames into the table's folder (inotify) count the saves exactly.
#include "qrecover_ros_test/harness.hpp"

#include <catch2/catch.hpp>

#include <qrecover/io/table_file.hpp>

#include <ros/ros.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <utility>

#include <sys/inotify.h>
#include <unistd.h>

namespace {

using namespace qrecover_ros_test;

/// Counts the renames onto one name in a folder, from when it is made.
class RenameCounter {
public:
  RenameCounter(const std::filesystem::path& dir, std::string name)
      : fd_(::inotify_init1(IN_NONBLOCK | IN_CLOEXEC)), name_(std::move(name)) {
    REQUIRE(fd_ >= 0);
    // IN_MOVED_FROM too: the kernel merges identical unread events, and the temporary's unique
    // name between two renames onto the table keeps each of them apart.
    REQUIRE(::inotify_add_watch(fd_, dir.c_str(), IN_MOVED_FROM | IN_MOVED_TO) >= 0);
  }
  RenameCounter(const RenameCounter&) = delete;
  RenameCounter& operator=(const RenameCounter&) = delete;
  ~RenameCounter() { ::close(fd_); }

  /// The renames onto the name since the last call (events queue until read).
  std::size_t take() {
    std::size_t count = 0;
    alignas(inotify_event) char buffer[16384];
    for (;;) {
      const ssize_t n = ::read(fd_, buffer, sizeof buffer);
      if (n <= 0) {
        return count;
      }
      for (ssize_t at = 0; at < n;) {
        const auto* event = reinterpret_cast<const inotify_event*>(buffer + at);
        REQUIRE((event->mask & IN_Q_OVERFLOW) == 0);
        if ((event->mask & IN_MOVED_TO) != 0 && event->len > 0 && name_ == event->name) {
          ++count;
        }
        at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
      }
    }
  }

private:
  int fd_;
  std::string name_;
};

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) {
    ++n;
  }
  return n;
}

std::string bytes_of(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("table: train mode saves after every episode (evaluations too) and evaluate mode never",
          "[ros]") {
  TempDir dir;
  RosMaster master(dir);
  int argc = 1;
  char name[] = "qrecover_table_saves_test";
  char* argv[] = {name, nullptr};
  ros::init(argc, argv, "qrecover_table_saves_test", ros::init_options::NoSigintHandler);
  REQUIRE(wait_until([] { return ros::master::check(); }, 10.0));
  ros::param::set("/use_sim_time", true);

  Process fake({"qrecover_fake_magni", "_bias_deg_s:=-10", "_time_scale:=5"},
               dir.path() / "fake.log");
  const std::filesystem::path table = dir.path() / "best.qtable";
  RenameCounter saves(dir.path(), table.filename().string());

  // best learns a trim, which evaluations move too.
  Process learner({"qrecover_magni_node", "_config:=best", "_episodes:=2", "_eval_every:=1",
                   "_seed:=3", "_qtable_path:=" + table.string()},
                  dir.path() / "learner.log");
  const std::optional<int> status = learner.wait_exit(150.0);
  const std::string log = learner.log_text();
  INFO(log);
  REQUIRE(status);
  REQUIRE(*status == 0);
  const std::size_t trained = occurrences(log, "qrecover: training episode ");
  const std::size_t evaluated = occurrences(log, "qrecover: evaluation ");
  CHECK(trained == 2);
  CHECK(evaluated >= 1);
  CHECK(saves.take() == trained + evaluated);
  CHECK(qrecover::io::load_table(table).meta.training_episodes == 2);

  // Evaluating only reads the file: not one save, the bytes as they were.
  ros::param::del("/qrecover_magni_node");
  const std::string before = bytes_of(table);
  Process evaluator({"qrecover_magni_node", "_config:=best", "_mode:=evaluate", "_episodes:=2",
                     "_seed:=4", "_qtable_path:=" + table.string()},
                    dir.path() / "evaluator.log");
  const std::optional<int> evaluated_status = evaluator.wait_exit(150.0);
  INFO(evaluator.log_text());
  REQUIRE(evaluated_status);
  CHECK(*evaluated_status == 0);
  CHECK(occurrences(evaluator.log_text(), "qrecover: evaluation ") == 2);
  CHECK(saves.take() == 0);
  CHECK(bytes_of(table) == before);

  learner.stop();
  evaluator.stop();
  fake.stop();
  ros::shutdown();
}
