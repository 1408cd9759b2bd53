// A child process saves new versions of a table in a loop and is killed with SIGKILL at random
// moments; after every kill the file must load and hold the version the child last reported
// saved, or the one after it (saved, killed before it could report), in full.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <iostream>
#include <string>

namespace {

constexpr std::size_t states = 400;
constexpr std::size_t actions = 9;

/// Version v of the table: every entry depends on v, so a mix of two versions is detected.
qrecover::io::DynamicTable version_table(std::uint64_t v) {
  qrecover::io::DynamicTable table(states, actions);
  for (std::size_t s = 0; s < states; ++s) {
    for (std::size_t a = 0; a < actions; ++a) {
      table.set_value(s, a, static_cast<double>(v) * 1000.0 + static_cast<double>(s) + a / 64.0);
      table.set_visits(s, a, v + s + a);
    }
  }
  return table;
}

qrecover::io::TableMeta version_meta(std::uint64_t v) {
  auto meta = qrecover::testing::example_meta(4, actions);
  meta.state_count = states;
  meta.training_episodes = static_cast<std::size_t>(v);
  return meta;
}

void save_version(const std::filesystem::path& file, std::uint64_t v) {
  qrecover::io::save_table(file, version_meta(v), version_table(v));
}

/// The loaded file's version, after checking that all of it belongs to that one version.
std::uint64_t loaded_version(const std::filesystem::path& file) {
  const auto loaded = qrecover::io::load_table(file);
  const std::uint64_t v = loaded.meta.training_episodes;
  const auto expected = version_table(v);
  REQUIRE(loaded.table.states() == states);
  REQUIRE(loaded.table.values() == expected.values());
  REQUIRE(loaded.table.visit_counts() == expected.visit_counts());
  return v;
}

void sleep_for_microseconds(double us) {
  const auto ns = static_cast<long>(us * 1000.0);
  ::timespec t{ns / 1000000000L, ns % 1000000000L};
  while (::nanosleep(&t, &t) != 0) {
  }
}

}  // namespace

TEST_CASE("SIGKILL at random moments during repeated saves never leaves the file unloadable") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "table.qtable";
  save_version(file, 0);

  // Kill delays range over a few save durations, so kills land before, in and between saves.
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t v = 1; v <= 5; ++v) {
    save_version(file, v);
  }
  const double save_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
      5.0;
  std::uint64_t current = loaded_version(file);
  REQUIRE(current == 5);

  constexpr int kills = 250;
  qrecover::Rng rng(2024);
  int found_previous = 0;
  int found_next = 0;
  int left_temporaries = 0;
  for (int round = 0; round < kills; ++round) {
    int fds[2];
    REQUIRE(::pipe(fds) == 0);
    const std::uint64_t first = current + 1;
    const ::pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::close(fds[0]);
      try {
        for (std::uint64_t v = first;; ++v) {
          save_version(file, v);
          // Reported only once save_table has returned: then v is on disk for sure.
          if (::write(fds[1], &v, sizeof v) != static_cast<::ssize_t>(sizeof v)) {
            ::_exit(3);
          }
        }
      } catch (...) {
        ::_exit(4);  // never return into Catch from the child
      }
    }
    ::close(fds[1]);
    sleep_for_microseconds(qrecover::uniform01(rng) * 3.0 * save_us);
    REQUIRE(::kill(pid, SIGKILL) == 0);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFSIGNALED(status));

    std::uint64_t reported = current;
    std::uint64_t v = 0;
    while (::read(fds[0], &v, sizeof v) == static_cast<::ssize_t>(sizeof v)) {
      reported = v;
    }
    ::close(fds[0]);

    INFO("round " << round << ": child last reported version " << reported);
    std::uint64_t on_disk = 0;
    REQUIRE_NOTHROW(on_disk = loaded_version(file));
    REQUIRE((on_disk == reported || on_disk == reported + 1));
    (on_disk == reported ? found_previous : found_next) += 1;
    current = on_disk;

    // A kill between creating the temporary file and renaming it leaves the temporary behind;
    // it is never read, and removing it is safe.
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      if (entry.path() != file) {
        ++left_temporaries;
        std::filesystem::remove(entry.path());
      }
    }
  }
  std::cout << "crash test: " << kills << " kills, one save ~" << static_cast<long>(save_us)
            << " us; file held the last reported version " << found_previous
            << " times, the next one " << found_next << " times; " << left_temporaries
            << " kills landed inside a save (temporary file left)\n";
  CHECK(found_previous + found_next == kills);
  // If no kill ever hit a save in progress, the test proved nothing: make that visible.
  CHECK(left_temporaries > 0);
}
