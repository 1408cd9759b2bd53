// Files a hostile user can hand to the table I/O (issue 12): device nodes and FIFOs as outputs
// and inputs, a dangling symbolic link as the table, two names for one file.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <string>

using qrecover::io::FileError;
using qrecover::io::OutputTarget;
using qrecover::io::TableFileError;
using qrecover::testing::run_in_child;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;
using qrecover::testing::spit;

namespace {

qrecover::io::DynamicTable small_table() {
  qrecover::io::DynamicTable table(3, 3);
  qrecover::testing::fill_example(table);
  return table;
}

qrecover::io::TableMeta small_meta() { return qrecover::testing::example_meta(1, 3); }

mode_t file_type(const std::filesystem::path& p) {
  struct ::stat status {};
  REQUIRE(::lstat(p.c_str(), &status) == 0);
  return status.st_mode & S_IFMT;
}

/// Runs `load_table(file)` in a child stopped by SIGALRM after 5 s (a FIFO used to hang it);
/// returns the child's result: exit 0 with the error message when refused.
qrecover::testing::ChildResult load_in_child(const std::filesystem::path& file) {
  return run_in_child([&](std::string& message) {
    ::alarm(5);
    try {
      (void)qrecover::io::load_table(file);
      message = "loaded";
      return 1;
    } catch (const TableFileError& e) {
      message = e.what();
      return 0;
    }
  });
}

}  // namespace

TEST_CASE("a device node as a table or output is refused and stays a device (item 2)") {
  ScratchDir dir;
  SECTION("/dev/full and /dev/null as a table") {
    for (const char* device : {"/dev/full", "/dev/null"}) {
      INFO(device);
      CHECK_THROWS_WITH(qrecover::io::save_table(device, small_meta(), small_table()),
                        Catch::StartsWith(device) &&
                            Catch::Contains("is a character device, not a regular file") &&
                            Catch::Contains("refusing to replace it"));
      CHECK(file_type(device) == S_IFCHR);
    }
  }
  SECTION("a node made with mknod, a FIFO") {
    const auto node = dir / "node";
    if (::mknod(node.c_str(), S_IFCHR | 0600, makedev(1, 7)) != 0) {  // /dev/full's numbers
      WARN("mknod needs root: only the FIFO is tried");
    } else {
      CHECK_THROWS_WITH(
          qrecover::io::write_output_file(node, "x\n"),
          Catch::Contains("is a character device") && Catch::Contains("refusing to replace it"));
      CHECK(file_type(node) == S_IFCHR);
    }
    const auto fifo = dir / "fifo";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    CHECK_THROWS_WITH(qrecover::io::save_table(fifo, small_meta(), small_table()),
                      Catch::Contains("is a FIFO (named pipe), not a regular file"));
    CHECK_THROWS_WITH(qrecover::io::write_output_file(fifo, "x\n"),
                      Catch::Contains("is a FIFO (named pipe), not a regular file"));
    CHECK(file_type(fifo) == S_IFIFO);
  }
  SECTION("directories and sockets as an output") {
    CHECK_THROWS_WITH(qrecover::io::write_output_file(dir.path(), "x"),
                      Catch::Contains("is a directory, not a regular file"));
  }
}

TEST_CASE("an output that is /dev/null or this process's standard output is written through") {
  CHECK(qrecover::io::output_target("/dev/null", true) == OutputTarget::null_device);
  CHECK_NOTHROW(qrecover::io::write_output_file("/dev/null", "discarded\n"));
  CHECK(file_type("/dev/null") == S_IFCHR);
  ScratchDir dir;
  const auto captured = dir / "stdout.txt";
  spit(captured, "before\n");
  struct ::stat before {};
  REQUIRE(::stat(captured.c_str(), &before) == 0);
  // In a child whose standard output is `captured`: the bytes go through the descriptor, after
  // what was printed, and the file is the same inode (not replaced by a rename).
  const auto child = run_in_child([&](std::string& message) {
    std::fflush(stdout);  // what the parent left buffered goes where it belongs, not into the file
    const int fd = ::open(captured.c_str(), O_WRONLY | O_APPEND);
    if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0) {
      message = "cannot redirect";
      return 2;
    }
    if (qrecover::io::output_target("/dev/stdout", true) != OutputTarget::standard_output) {
      message = "/dev/stdout is not seen as standard output";
      return 1;
    }
    std::printf("printed\n");
    qrecover::io::write_output_file("/dev/stdout", "written\n");
    std::fflush(stdout);
    return 0;
  });
  INFO(child.message);
  REQUIRE(child.exited_with(0));
  CHECK(slurp(captured) == "before\nprinted\nwritten\n");
  struct ::stat after {};
  REQUIRE(::stat(captured.c_str(), &after) == 0);
  CHECK(after.st_ino == before.st_ino);
  // Without streams (a table), standard output is not an output.
  CHECK_THROWS_WITH(qrecover::io::output_target("/dev/null", false),
                    Catch::Contains("is a character device"));
}

TEST_CASE("a dangling symbolic link as the table is kept: its target is created (item 3)") {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "tables");
  const auto link = dir / "current.qtable";
  std::filesystem::create_symlink("tables/robot.qtable", link);
  qrecover::io::save_table(link, small_meta(), small_table());
  CHECK(std::filesystem::is_symlink(std::filesystem::symlink_status(link)));
  CHECK(std::filesystem::is_regular_file(dir / "tables" / "robot.qtable"));
  CHECK(qrecover::io::load_table(link).table.visits(1, 2) == 102);
  // A chain of two links, the last dangling.
  std::filesystem::create_symlink("current.qtable", dir / "alias.qtable");
  std::filesystem::remove(dir / "tables" / "robot.qtable");
  qrecover::io::save_table(dir / "alias.qtable", small_meta(), small_table());
  CHECK(std::filesystem::is_symlink(std::filesystem::symlink_status(dir / "alias.qtable")));
  CHECK(std::filesystem::is_symlink(std::filesystem::symlink_status(link)));
  CHECK(std::filesystem::is_regular_file(dir / "tables" / "robot.qtable"));
}

TEST_CASE("a FIFO or a character device as the table is refused at once (item 7)") {
  ScratchDir dir;
  const auto fifo = dir / "fifo.qtable";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const auto from_fifo = load_in_child(fifo);
  INFO(from_fifo.message);
  REQUIRE(from_fifo.exited_with(0));  // not killed by the alarm: it did not wait for a writer
  CHECK_THAT(from_fifo.message, Catch::StartsWith(fifo.string()) &&
                                    Catch::Contains("is a FIFO (named pipe), not a regular file"));
  const auto from_zero = load_in_child("/dev/zero");
  INFO(from_zero.message);
  REQUIRE(from_zero.exited_with(0));
  CHECK_THAT(from_zero.message, Catch::StartsWith("/dev/zero") &&
                                    Catch::Contains("is a character device, not a regular file"));
  CHECK_THROWS_WITH(qrecover::io::backup_file(fifo), Catch::Contains("is a FIFO"));
}

TEST_CASE("same_file sees one file behind a path, a hard link and a symbolic link (item 1)") {
  ScratchDir dir;
  const auto a = dir / "a.qtable";
  spit(a, "x");
  std::filesystem::create_hard_link(a, dir / "hard");
  std::filesystem::create_symlink("a.qtable", dir / "soft");
  spit(dir / "other", "x");
  CHECK(qrecover::io::same_file(a, a));
  CHECK(qrecover::io::same_file(a, dir / "." / "a.qtable"));
  CHECK(qrecover::io::same_file(a, dir / "hard"));
  CHECK(qrecover::io::same_file(dir / "soft", dir / "hard"));
  CHECK_FALSE(qrecover::io::same_file(a, dir / "other"));
  // Names that do not exist yet: one file when they lead to one name.
  std::filesystem::create_symlink("new.csv", dir / "dangling");
  CHECK(qrecover::io::same_file(dir / "new.csv", dir / "dangling"));
  CHECK(qrecover::io::same_file(dir / "new.csv", dir / "." / "new.csv"));
  CHECK_FALSE(qrecover::io::same_file(dir / "new.csv", dir / "new2.csv"));
  CHECK_FALSE(qrecover::io::same_file(dir / "new.csv", a));
}

TEST_CASE("outputs are probed before the work: folder, disk and name (item 13)") {
  ScratchDir dir;
  // A name near the 255-byte limit: its temporaries still fit (the name is cut in them).
  const auto long_name = dir / (std::string(240, 'n') + ".qtable");
  CHECK_NOTHROW(qrecover::io::probe_output(long_name, false, 4096));
  qrecover::io::save_table(long_name, small_meta(), small_table());
  CHECK(qrecover::io::load_table(long_name).table.states() == 3);
  CHECK(qrecover::testing::entry_count(dir.path()) == 1);  // the probe left nothing
  CHECK_THROWS_WITH(qrecover::io::probe_output(dir / std::string(300, 'n'), false, 1),
                    Catch::Contains("File name too long"));
  // An unwritable folder, as a user who is not root; a file that is not there is not said to
  // be unchanged.
  const auto locked = dir / "locked";
  std::filesystem::create_directory(locked);
  ::chmod(dir.path().c_str(), 0755);
  ::chmod(locked.c_str(), 0555);
  const auto child = run_in_child([&](std::string& message) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) {
      message = "cannot drop privileges";
      return 2;
    }
    try {
      qrecover::io::probe_output(locked / "new.qtable", false, 4096);
      message = "probed an unwritable folder";
      return 1;
    } catch (const FileError& e) {
      message = e.what();
    }
    return 0;
  });
  ::chmod(locked.c_str(), 0755);
  INFO(child.message);
  REQUIRE(child.exited_with(0));
  CHECK_THAT(child.message, Catch::Contains("new.qtable") && Catch::Contains("Permission denied") &&
                                Catch::Contains("nothing was written") &&
                                !Catch::Contains("existing file"));
  CHECK(qrecover::testing::entry_count(locked) == 0);
}
