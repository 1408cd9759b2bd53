// One writer per table: TableLock refuses a second holder (in this process or another), names
// the table and the holder's pid, survives the atomic rename of a save, follows a symbolic link
// to the table, refuses a link planted at the lock's name, and is released when its holder dies.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <string>

using qrecover::io::FileError;
using qrecover::io::TableLock;
using qrecover::io::TableLockedError;
using qrecover::testing::run_in_child;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;
using qrecover::testing::spit;

namespace {

/// Tries to lock `table` in a forked child; returns the child's exit code: 0 locked, 1 refused
/// as taken (the message then holds the holder's pid as reported), 2 another error.
qrecover::testing::ChildResult try_in_child(const std::filesystem::path& table) {
  return run_in_child([&](std::string& message) {
    try {
      const TableLock lock = TableLock::acquire(table);
      return 0;
    } catch (const TableLockedError& e) {
      message = e.holder_pid() ? std::to_string(*e.holder_pid()) : "unknown";
      message += "|" + std::string(e.what());
      return 1;
    } catch (const FileError& e) {
      message = e.what();
      return 2;
    }
  });
}

void save_example(const std::filesystem::path& file) {
  auto meta = qrecover::testing::example_meta(1, 3);
  qrecover::io::DynamicTable table(meta.state_count, 3);
  qrecover::testing::fill_example(table);
  qrecover::io::save_table(file, meta, table);
}

}  // namespace

TEST_CASE("a second lock on one table is refused, naming the table and the holder's pid") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  const TableLock lock = TableLock::acquire(table);
  CHECK(lock.held());
  CHECK(lock.lock_file() == dir / "robot.qtable.lock");
  CHECK(slurp(lock.lock_file()) == std::to_string(::getpid()) + "\n");

  SECTION("in this process") {
    try {
      (void)TableLock::acquire(table);
      FAIL("the second lock was granted");
    } catch (const TableLockedError& e) {
      CHECK(e.file() == table);
      REQUIRE(e.holder_pid());
      CHECK(*e.holder_pid() == static_cast<long>(::getpid()));
      CHECK_THAT(e.what(), Catch::Contains(table.string()) &&
                               Catch::Contains("this process (pid " + std::to_string(::getpid())));
    }
  }
  SECTION("in another process") {
    const auto child = try_in_child(table);
    REQUIRE(child.exited_with(1));
    CHECK(child.message.rfind(std::to_string(::getpid()) + "|", 0) == 0);
    CHECK_THAT(child.message,
               Catch::Contains(table.string()) &&
                   Catch::Contains("another process (pid " + std::to_string(::getpid()) + ")"));
  }
}

TEST_CASE("a released lock, or one whose holder died, can be taken again") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  {
    TableLock lock = TableLock::acquire(table);
    TableLock moved = std::move(lock);
    CHECK_FALSE(lock.held());  // NOLINT(bugprone-use-after-move): the moved-from state is defined
    CHECK(try_in_child(table).exited_with(1));
    moved.release();
    CHECK(try_in_child(table).exited_with(0));
  }
  // A holder killed without any cleanup: the kernel drops the lock with the process.
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const ::pid_t holder = ::fork();
  REQUIRE(holder >= 0);
  if (holder == 0) {
    ::close(ready[0]);
    try {
      const TableLock lock = TableLock::acquire(table);
      (void)::write(ready[1], "x", 1);
      ::pause();
    } catch (...) {
    }
    ::_exit(3);
  }
  ::close(ready[1]);
  char byte = 0;
  REQUIRE(::read(ready[0], &byte, 1) == 1);
  ::close(ready[0]);
  const auto while_held = try_in_child(table);
  CHECK(while_held.exited_with(1));
  CHECK(while_held.message.rfind(std::to_string(holder) + "|", 0) == 0);
  ::kill(holder, SIGKILL);
  int status = 0;
  ::waitpid(holder, &status, 0);
  CHECK(try_in_child(table).exited_with(0));
}

TEST_CASE("the lock survives the atomic rename of every save") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  save_example(table);
  const TableLock lock = TableLock::acquire(table);
  // Kept open, the old inode cannot be reused for the new file.
  const int old_table = ::open(table.c_str(), O_RDONLY);
  REQUIRE(old_table >= 0);
  struct ::stat before {};
  REQUIRE(::fstat(old_table, &before) == 0);
  save_example(table);  // a new inode replaces the table
  save_example(table);
  struct ::stat after {};
  REQUIRE(::stat(table.c_str(), &after) == 0);
  ::close(old_table);
  REQUIRE(before.st_ino != after.st_ino);
  CHECK(try_in_child(table).exited_with(1));
}

TEST_CASE("a symbolic link and its target share one lock; a link at the lock's name is refused") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  const auto link = dir / "current.qtable";
  std::filesystem::create_symlink("robot.qtable", link);  // dangling: the table is not there yet
  {
    const TableLock lock = TableLock::acquire(link);
    CHECK(lock.lock_file() == dir / "robot.qtable.lock");
    CHECK(try_in_child(table).exited_with(1));
  }
  const auto victim = dir / "victim";
  spit(victim, "precious\n");
  std::filesystem::remove(dir / "robot.qtable.lock");
  std::filesystem::create_symlink(victim, dir / "robot.qtable.lock");
  const auto planted = try_in_child(table);
  CHECK(planted.exited_with(2));
  CHECK_THAT(planted.message, Catch::Contains("symbolic link") && Catch::Contains(table.string()));
  CHECK(slurp(victim) == "precious\n");
}

TEST_CASE("a lock file that cannot be created is a FileError naming the table") {
  ScratchDir dir;
  const auto table = dir / "no-such-folder" / "robot.qtable";
  try {
    (void)TableLock::acquire(table);
    FAIL("locked a table in a missing folder");
  } catch (const TableLockedError&) {
    FAIL("reported as taken");
  } catch (const FileError& e) {
    CHECK(e.file() == table);
    CHECK_THAT(e.what(), Catch::Contains("cannot create lock file") &&
                             Catch::Contains("No such file or directory"));
  }
}

TEST_CASE("taking the lock removes the temporaries of killed saves, and only those (item 14)") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  save_example(table);
  const ::pid_t gone = ::fork();
  REQUIRE(gone >= 0);
  if (gone == 0) {
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(gone, &status, 0) == gone);
  const auto stale = dir / (".robot.qtable.tmp." + std::to_string(gone) + ".3");
  const auto live = dir / (".robot.qtable.tmp." + std::to_string(::getpid()) + ".0");
  const auto other_table = dir / (".other.qtable.tmp." + std::to_string(gone) + ".0");
  const auto not_ours = dir / ".robot.qtable.tmp.notapid";
  for (const auto& p : {stale, live, other_table, not_ours}) {
    spit(p, "partial");
  }
  const TableLock lock = TableLock::acquire(table);
  REQUIRE(lock.removed_temporaries().size() == 1);
  CHECK(lock.removed_temporaries().front() == stale);
  CHECK_FALSE(std::filesystem::exists(stale));
  CHECK(std::filesystem::exists(live));
  CHECK(std::filesystem::exists(other_table));
  CHECK(std::filesystem::exists(not_ours));
  CHECK(qrecover::io::load_table(table).table.states() == 3);
}

TEST_CASE(
    "a lock file with a second name, or holding more than a pid, is never written (issue 23)") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  const auto other = dir / "robot.qtable.bak";
  spit(other, "the old table\n");
  SECTION("a hard link to another file") {
    REQUIRE(::link(other.c_str(), (dir / "robot.qtable.lock").c_str()) == 0);
    CHECK_THROWS_WITH(TableLock::acquire(table), Catch::Contains("has 2 names (hard links)"));
  }
  SECTION("a file of notes") {
    spit(dir / "robot.qtable.lock", "my notes\n");
    CHECK_THROWS_WITH(TableLock::acquire(table),
                      Catch::Contains("holds something other than a pid"));
    CHECK(slurp(dir / "robot.qtable.lock") == "my notes\n");
  }
  CHECK(slurp(other) == "the old table\n");
}

TEST_CASE("a lock whose file was removed or replaced is no longer held (issue 23)") {
  ScratchDir dir;
  const auto table = dir / "robot.qtable";
  const TableLock lock = TableLock::acquire(table);
  CHECK_NOTHROW(lock.require_held());
  SECTION("removed") {
    std::filesystem::remove(lock.lock_file());
    CHECK_THROWS_WITH(lock.require_held(), Catch::Contains("was removed or replaced"));
    // The name is free: a second lock is granted, and is held.
    const TableLock second = TableLock::acquire(table);
    CHECK_NOTHROW(second.require_held());
  }
  SECTION("replaced") {
    spit(dir / "new.lock", "");
    std::filesystem::rename(dir / "new.lock", lock.lock_file());
    CHECK_THROWS_WITH(lock.require_held(), Catch::Contains("was removed or replaced"));
  }
}
