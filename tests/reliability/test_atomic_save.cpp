// A failed save leaves the old file exactly as it was, removes its temporary file and says why:
// disk full (a tiny tmpfs, and RLIMIT_FSIZE), an unwritable or missing directory. Backups.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <csignal>
#include <string>

using qrecover::io::TableFileError;
using qrecover::testing::entry_count;
using qrecover::testing::run_in_child;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;

namespace {

/// A table of about `states` * 130 bytes of text.
qrecover::io::DynamicTable big_table(std::size_t states) {
  qrecover::io::DynamicTable table(states, 9);
  for (std::size_t s = 0; s < states; ++s) {
    for (std::size_t a = 0; a < 9; ++a) {
      table.set_value(s, a, -1.0 / static_cast<double>(s + a + 3));
      table.set_visits(s, a, s + a);
    }
  }
  return table;
}

qrecover::io::TableMeta meta_for(std::size_t states) {
  auto meta = qrecover::testing::example_meta(1, 9);
  meta.state_count = states;
  return meta;
}

/// Saves a small table as the "old" file and returns its bytes.
std::string save_old(const std::filesystem::path& file) {
  qrecover::io::save_table(file, meta_for(4), big_table(4));
  return slurp(file);
}

/// A tmpfs of `bytes` mounted on a fresh directory for the scope; unmounted at the end.
class TinyTmpfs {
public:
  TinyTmpfs(const std::filesystem::path& where, std::size_t bytes) : where_(where) {
    std::filesystem::create_directory(where_);
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", where_.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  TinyTmpfs(const TinyTmpfs&) = delete;
  TinyTmpfs& operator=(const TinyTmpfs&) = delete;
  ~TinyTmpfs() {
    if (mounted_) {
      ::umount2(where_.c_str(), MNT_DETACH);
    }
  }
  bool mounted() const noexcept { return mounted_; }

private:
  std::filesystem::path where_;
  bool mounted_ = false;
};

}  // namespace

TEST_CASE("a save replaces the old file and leaves no temporary file") {
  ScratchDir dir;
  const auto file = dir / "table.qtable";
  const std::string old_bytes = save_old(file);
  ::chmod(file.c_str(), 0640);
  qrecover::io::save_table(file, meta_for(50), big_table(50));
  CHECK(slurp(file) != old_bytes);
  CHECK(qrecover::io::load_table(file).table.states() == 50);
  CHECK(entry_count(dir.path()) == 1);
  struct ::stat status {};
  REQUIRE(::stat(file.c_str(), &status) == 0);
  CHECK((status.st_mode & 07777) == 0640);  // the replaced file's permissions are kept
}

TEST_CASE("a save through a symbolic link replaces the file it points to") {
  ScratchDir dir;
  const auto real = dir / "real.qtable";
  const auto link = dir / "link.qtable";
  save_old(real);
  std::filesystem::create_symlink(real, link);
  qrecover::io::save_table(link, meta_for(7), big_table(7));
  CHECK(std::filesystem::is_symlink(link));
  CHECK(qrecover::io::load_table(real).table.states() == 7);
  CHECK(entry_count(dir.path()) == 2);
}

TEST_CASE("disk full on a tiny tmpfs: the old file survives and the error says why") {
  ScratchDir dir;
  TinyTmpfs tmpfs(dir / "mnt", 64 * 1024);
  if (!tmpfs.mounted()) {
    WARN("cannot mount a tmpfs here (needs root): disk-full is covered by RLIMIT_FSIZE below");
    return;
  }
  const auto file = dir / "mnt" / "table.qtable";
  const std::string old_bytes = save_old(file);
  try {
    qrecover::io::save_table(file, meta_for(2000), big_table(2000));  // ~250 kB > 64 kB
    FAIL("saved 250 kB on a 64 kB file system");
  } catch (const TableFileError& e) {
    INFO(e.what());
    CHECK(e.file() == file);
    CHECK_THAT(e.what(), Catch::StartsWith(file.string()) &&
                             Catch::Contains("No space left on device (errno 28)") &&
                             Catch::Contains("the existing file is unchanged"));
  }
  CHECK(slurp(file) == old_bytes);
  CHECK(entry_count(dir / "mnt") == 1);
  // Once there is room again, saving works.
  CHECK_NOTHROW(qrecover::io::save_table(file, meta_for(100), big_table(100)));
}

TEST_CASE("a write cut short by RLIMIT_FSIZE: the old file survives, the temporary is removed") {
  ScratchDir dir;
  const auto file = dir / "table.qtable";
  const std::string old_bytes = save_old(file);
  REQUIRE(old_bytes.size() < 16 * 1024);
  const auto child = run_in_child([&](std::string& message) {
    std::signal(SIGXFSZ, SIG_IGN);  // get EFBIG instead of being killed
    const ::rlimit limit{16 * 1024, 16 * 1024};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) {
      message = "setrlimit failed";
      return 2;
    }
    try {
      qrecover::io::save_table(file, meta_for(2000), big_table(2000));
    } catch (const TableFileError& e) {
      message = e.what();
      return 0;
    }
    message = "saved past RLIMIT_FSIZE";
    return 1;
  });
  INFO(child.message);
  REQUIRE(child.exited_with(0));
  CHECK_THAT(child.message, Catch::StartsWith(file.string()) &&
                                Catch::Contains("cannot write temporary file") &&
                                Catch::Contains("File too large") &&
                                Catch::Contains("the existing file is unchanged"));
  CHECK(slurp(file) == old_bytes);
  CHECK(entry_count(dir.path()) == 1);
}

TEST_CASE("an unwritable directory: the old file survives and the error says why") {
  ScratchDir dir;
  const auto sub = dir / "locked";
  std::filesystem::create_directory(sub);
  const auto file = sub / "table.qtable";
  const std::string old_bytes = save_old(file);
  ::chmod(dir.path().c_str(), 0755);
  ::chmod(sub.c_str(), 0555);
  const auto child = run_in_child([&](std::string& message) {
    // Root ignores permission bits: drop to "nobody" so that 0555 means read-only.
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) {
      message = "cannot drop privileges";
      return 2;
    }
    try {
      qrecover::io::save_table(file, meta_for(5), big_table(5));
      message = "saved into a read-only directory";
      return 1;
    } catch (const TableFileError& e) {
      message = e.what();
    }
    try {
      (void)qrecover::io::backup_file(file);
      message += "\nbacked up into a read-only directory";
      return 1;
    } catch (const qrecover::io::FileError& e) {
      message += "\n";
      message += e.what();
    }
    return 0;
  });
  ::chmod(sub.c_str(), 0755);
  INFO(child.message);
  REQUIRE(child.exited_with(0));
  CHECK_THAT(child.message, Catch::StartsWith(file.string()) &&
                                Catch::Contains("cannot create a temporary file in directory") &&
                                Catch::Contains("Permission denied (errno 13)") &&
                                Catch::Contains("the existing file is unchanged"));
  CHECK(slurp(file) == old_bytes);
  CHECK(entry_count(sub) == 1);
}

TEST_CASE("saving into a missing directory, under a file, or over a directory fails clearly") {
  ScratchDir dir;
  CHECK_THROWS_WITH(
      qrecover::io::save_table(dir / "no/such/dir/t.qtable", meta_for(3), big_table(3)),
      Catch::Contains("no/such/dir/t.qtable") && Catch::Contains("No such file or directory"));
  qrecover::testing::spit(dir / "plain", "x");
  CHECK_THROWS_WITH(qrecover::io::save_table(dir / "plain" / "t.qtable", meta_for(3), big_table(3)),
                    Catch::Contains("Not a directory"));
  std::filesystem::create_directory(dir / "is-a-dir");
  CHECK_THROWS_WITH(
      qrecover::io::save_table(dir / "is-a-dir", meta_for(3), big_table(3)),
      Catch::Contains("is-a-dir: is a directory, not a regular file: refusing to replace it"));
  CHECK(entry_count(dir.path()) == 2);  // "plain" and "is-a-dir": no temporary left
  CHECK(std::filesystem::is_empty(dir / "is-a-dir"));
}

TEST_CASE("backup_file keeps every earlier backup and leaves the file in place") {
  ScratchDir dir;
  const auto file = dir / "table.qtable";
  const std::string first = save_old(file);
  const auto backup = qrecover::io::backup_file(file);
  CHECK(backup == dir / "table.qtable.bak");
  CHECK(slurp(backup) == first);
  CHECK(slurp(file) == first);

  qrecover::io::save_table(file, meta_for(9), big_table(9));
  const std::string second = slurp(file);
  const auto backup1 = qrecover::io::backup_file(file);
  CHECK(backup1 == dir / "table.qtable.bak.1");
  CHECK(slurp(backup1) == second);
  CHECK(slurp(backup) == first);  // never overwritten
  CHECK(entry_count(dir.path()) == 3);

  // A damaged file is backed up byte for byte (that is when --force-new is used).
  qrecover::testing::spit(file, std::string("\0\1garbage", 9));
  CHECK(slurp(qrecover::io::backup_file(file)) == std::string("\0\1garbage", 9));

  CHECK_THROWS_WITH(qrecover::io::backup_file(dir / "absent"),
                    Catch::Contains("absent") && Catch::Contains("No such file or directory"));
}
