// One writer per table file: an advisory lock held for as long as a program trains into a table.
//
//   const auto lock = qrecover::io::TableLock::acquire("magni.qtable");  // throws if taken
//   ... load, train, save as often as you like ...
//   // the lock is released when `lock` is destroyed (or the process ends, however it ends)
//
// The lock is flock(2) on a side file, TABLE.lock, next to the file the table path names once
// its symbolic links are followed. Not on the table itself: every save renames a new inode over
// the table, and a lock held on the old inode would no longer exclude anyone. qrecover never
// replaces or removes the side file (another process could then lock a fresh inode while the
// holder still holds the old one), so it stays beside the table, holding the pid of the last
// holder; acquire() locks only a file its name still names, and require_held() (before every
// save) finds a lock file that someone else removed or replaced. Only a regular file with one
// name holding a pid is ever opened as a lock file. The folder is opened once, by acquire(), and
// every later look at the lock file and its temporaries goes through it (a save too, through
// LearnerStore's SaveTarget): a component of its path replaced by a symbolic link changes nothing.
// flock is released by the kernel when the holder dies, so a kill never leaves a stale lock.
// Advisory: it keeps out programs that take it (qrecover-sim train, the ROS learner node), not a
// program that writes the file without asking. Two hard links to one table are two names with two
// lock files: name a table by one path (a symbolic link is fine). Under the lock, acquire() removes
// the temporary files that killed saves of this table left behind.
#pragma once

#include "qrecover/io/atomic_file.hpp"

#include <fmt/format.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace qrecover::io {

/// Another process (or another TableLock in this one) holds the table's lock.
class TableLockedError : public FileError {
public:
  TableLockedError(std::filesystem::path table, std::filesystem::path lock_file,
                   std::optional<long> holder)
      : FileError(std::move(table), 0, describe(lock_file, holder)), holder_(holder) {}
  /// The pid written into the lock file by its holder; nullopt if it could not be read (the
  /// holder had locked but not yet written it).
  std::optional<long> holder_pid() const noexcept { return holder_; }

private:
  static std::string describe(const std::filesystem::path& lock_file, std::optional<long> holder) {
    const std::string who = !holder ? std::string("another process (pid unknown)")
                            : *holder == static_cast<long>(::getpid())
                                ? fmt::format("this process (pid {})", *holder)
                                : fmt::format("another process (pid {})", *holder);
    return fmt::format(
        "the table is in use by {}: its lock file '{}' is locked. Run one trainer per table "
        "file; wait for the other to finish or stop it",
        who, lock_file.string());
  }
  std::optional<long> holder_;
};

class TableLock {
public:
  /// Locks `table` (which need not exist yet) for this object's lifetime. Never waits: throws
  /// TableLockedError naming the table, the lock file and the holder's pid when the lock is
  /// taken, and FileError when the lock file cannot be created or locked.
  static TableLock acquire(const std::filesystem::path& table) {
    const std::filesystem::path lock_path = lock_file_for(table);
    TableLock lock(table, detail::resolve_link(table), lock_path);
    lock.dir_.reset(detail::open_directory(detail::directory_of(lock.target_)));
    if (lock.dir_.get() < 0) {
      throw FileError(table, 0,
                      fmt::format("cannot create lock file '{}': {}", lock_path.string(),
                                  detail::errno_text(errno)));
    }
    // A lock file removed or replaced between our open() and flock() would be a lock on a
    // name nobody else opens: lock again until the name is the file locked.
    for (int attempt = 0; attempt < 100; ++attempt) {
      detail::UniqueFd fd = lock.open_lock_file();
      int result = 0;
      do {
        result = ::flock(fd.get(), LOCK_EX | LOCK_NB);
      } while (result != 0 && errno == EINTR);
      if (result != 0) {
        const int error = errno;
        if (error == EWOULDBLOCK) {
          throw TableLockedError(table, lock_path, read_holder(fd.get()));
        }
        throw FileError(
            table, 0,
            fmt::format("cannot lock '{}': {}", lock_path.string(), detail::errno_text(error)));
      }
      if (!lock.names_this_file(fd.get())) {
        continue;
      }
      // Best effort: the pid only makes a contender's message more useful.
      const std::string pid = fmt::format("{}\n", static_cast<long>(::getpid()));
      if (::ftruncate(fd.get(), 0) == 0) {
        (void)::pwrite(fd.get(), pid.data(), pid.size(), 0);
      }
      lock.fd_ = std::move(fd);
      lock.remove_stale_temporaries();
      return lock;
    }
    throw FileError(table, 0,
                    fmt::format("lock file '{}' keeps being removed or replaced while it is locked",
                                lock_path.string()));
  }

  /// Throws FileError unless the lock file's name still names the file this lock holds: once it
  /// is removed or replaced another trainer can lock the new name, and this lock excludes no
  /// one. Call before every write of the table.
  void require_held() const {
    if (fd_.get() < 0 || !names_this_file(fd_.get())) {
      throw FileError(
          table_, 0,
          fmt::format("its lock file '{}' was removed or replaced while this program held it: "
                      "another trainer may hold the table now; refusing to save",
                      lock_file_.string()));
    }
  }

  /// The temporary files of earlier saves that acquire() removed: left by a save that was killed
  /// before its rename (their pid is gone), they are never read and would pile up.
  const std::vector<std::filesystem::path>& removed_temporaries() const noexcept {
    return removed_;
  }

  TableLock(TableLock&& other) noexcept = default;
  TableLock& operator=(TableLock&& other) noexcept = default;
  TableLock(const TableLock&) = delete;
  TableLock& operator=(const TableLock&) = delete;
  ~TableLock() = default;  // closing the descriptor releases the lock

  /// Releases the lock now (closing the descriptor releases it); the lock file stays.
  void release() noexcept { fd_.close(); }
  bool held() const noexcept { return fd_.get() >= 0; }
  const std::filesystem::path& table() const noexcept { return table_; }
  const std::filesystem::path& lock_file() const noexcept { return lock_file_; }
  /// The table's file, its links followed when locked: the file beside the lock file.
  const std::filesystem::path& target() const noexcept { return target_; }
  /// The folder of both, held open since acquire() (for SaveTarget).
  int directory_fd() const noexcept { return dir_.get(); }

private:
  TableLock(std::filesystem::path table, std::filesystem::path target,
            std::filesystem::path lock_file)
      : table_(std::move(table)),
        target_(std::move(target)),
        lock_file_(std::move(lock_file)),
        lock_name_(lock_file_.filename().string()) {}

  /// Under the lock no other trainer saves this table, so a temporary file of it whose saver's
  /// pid no longer runs is stale. Only what a save of this table provably left is removed: a
  /// name that is exactly the prefix, a pid and a counter (TempFile's), of a regular file (not
  /// a link) with no other name, owned by this user. One whose pid runs is left alone (a
  /// program saving the table without the lock).
  void remove_stale_temporaries() {
    const std::string prefix = detail::temp_name_prefix(target_);
    // The names first, then the removals: the listing is not changed under the reader.
    std::vector<std::string> names;
    const int listed = ::fcntl(dir_.get(), F_DUPFD_CLOEXEC, STDERR_FILENO + 1);
    DIR* listing = listed >= 0 ? ::fdopendir(listed) : nullptr;
    if (listing == nullptr && listed >= 0) {
      ::close(listed);
    }
    if (listing != nullptr) {  // closedir closes `listed`
      ::rewinddir(listing);
      while (const struct ::dirent* entry = ::readdir(listing)) {
        if (std::string_view(entry->d_name).compare(0, prefix.size(), prefix) == 0) {
          names.emplace_back(entry->d_name);
        }
      }
      ::closedir(listing);
    }
    for (const std::string& name : names) {
      const std::optional<long> pid = temp_name_pid(std::string_view(name).substr(prefix.size()));
      if (!pid || ::kill(static_cast<::pid_t>(*pid), 0) == 0 || errno != ESRCH) {
        continue;  // not a temporary's name, or the saver runs (or may: EPERM)
      }
      struct ::stat status {};
      if (::fstatat(dir_.get(), name.c_str(), &status, AT_SYMLINK_NOFOLLOW) != 0 ||
          !S_ISREG(status.st_mode) || status.st_nlink != 1 || status.st_uid != ::geteuid()) {
        continue;
      }
      if (::unlinkat(dir_.get(), name.c_str(), 0) == 0) {
        removed_.push_back(detail::directory_of(target_) / name);
      }
    }
  }

  /// The pid of "PID.COUNTER" (both plain decimal, nothing after), the end of a TempFile name.
  static std::optional<long> temp_name_pid(std::string_view rest) noexcept {
    const auto digits = [](std::string_view text) {
      return !text.empty() && text.size() <= 19 &&
             text.find_first_not_of("0123456789") == std::string_view::npos;
    };
    const std::size_t dot = rest.find('.');
    if (dot == std::string_view::npos || !digits(rest.substr(0, dot)) ||
        !digits(rest.substr(dot + 1))) {
      return std::nullopt;
    }
    long pid = 0;
    const auto [ptr, error] = std::from_chars(rest.data(), rest.data() + dot, pid);
    if (error != std::errc() || pid <= 0) {
      return std::nullopt;
    }
    return pid;
  }

  /// Opens the lock file, creating it when absent. Nothing but a lock file of ours is ever
  /// opened for writing: a symbolic link, a device, a FIFO, a file with a second name (a hard
  /// link: its other name would be truncated) or one holding anything but a pid is refused
  /// before it is opened, and checked again once open (the same file, still so).
  detail::UniqueFd open_lock_file() const {
    const std::filesystem::path& table = table_;
    const std::filesystem::path& lock_path = lock_file_;
    const char* name = lock_name_.c_str();
    constexpr int flags = O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NOCTTY | O_NONBLOCK;
    for (int attempt = 0; attempt < 100; ++attempt) {
      struct ::stat before {};
      const bool existed = ::fstatat(dir_.get(), name, &before, AT_SYMLINK_NOFOLLOW) == 0;
      if (!existed && errno != ENOENT) {
        throw FileError(table, 0,
                        fmt::format("cannot look at lock file '{}': {}", lock_path.string(),
                                    detail::errno_text(errno)));
      }
      if (existed) {
        refuse_unless_lock_file(table, lock_path, before);
      }
      detail::UniqueFd fd(detail::off_standard_streams(
          ::openat(dir_.get(), name, existed ? flags : flags | O_CREAT | O_EXCL, 0666)));
      if (fd.get() < 0) {
        const int error = errno;
        if (existed ? error == ENOENT : error == EEXIST) {
          continue;  // removed or created since lstat: look again
        }
        throw FileError(
            table, 0,
            error == ELOOP ? fmt::format("lock file '{}' is a symbolic link; refusing to follow it",
                                         lock_path.string())
                           : fmt::format("cannot create lock file '{}': {}", lock_path.string(),
                                         detail::errno_text(error)));
      }
      struct ::stat opened {};
      if (::fstat(fd.get(), &opened) != 0) {
        throw FileError(table, 0,
                        fmt::format("cannot stat lock file '{}': {}", lock_path.string(),
                                    detail::errno_text(errno)));
      }
      if (existed && !detail::same_inode(before, opened)) {
        continue;  // replaced between lstat and open
      }
      refuse_unless_lock_file(table, lock_path, opened);
      if (existed && !holds_only_a_pid(fd.get())) {
        throw FileError(table, 0,
                        fmt::format("lock file '{}' holds something other than a pid: it is not a "
                                    "lock file of qrecover's; refusing to overwrite it (move it "
                                    "away if it is not needed)",
                                    lock_path.string()));
      }
      return fd;
    }
    throw FileError(table, 0,
                    fmt::format("lock file '{}' keeps being created and removed by another "
                                "program",
                                lock_path.string()));
  }

  static void refuse_unless_lock_file(const std::filesystem::path& table,
                                      const std::filesystem::path& lock_path,
                                      const struct ::stat& status) {
    if (S_ISLNK(status.st_mode)) {
      throw FileError(table, 0,
                      fmt::format("lock file '{}' is a symbolic link; refusing to follow it",
                                  lock_path.string()));
    }
    if (!S_ISREG(status.st_mode)) {
      throw FileError(table, 0,
                      fmt::format("lock file '{}' is {}, not a regular file; refusing to open it",
                                  lock_path.string(), detail::kind_of(status.st_mode)));
    }
    if (status.st_nlink > 1) {
      throw FileError(table, 0,
                      fmt::format("lock file '{}' has {} names (hard links): it is another file "
                                  "too; refusing to write to it",
                                  lock_path.string(), static_cast<unsigned long>(status.st_nlink)));
    }
  }

  /// Empty, or a pid and a newline: what acquire() writes.
  static bool holds_only_a_pid(int fd) noexcept {
    char buffer[34] = {};
    const ::ssize_t n = ::pread(fd, buffer, sizeof buffer, 0);
    if (n < 0 || n == static_cast<::ssize_t>(sizeof buffer)) {
      return false;
    }
    ::ssize_t i = 0;
    while (i < n && buffer[i] >= '0' && buffer[i] <= '9') {
      ++i;
    }
    return i == n || (i > 0 && i + 1 == n && buffer[i] == '\n');
  }

  /// Whether the lock file's name names the open file `fd` (not removed, not replaced).
  bool names_this_file(int fd) const noexcept {
    struct ::stat named {};
    struct ::stat held {};
    return ::fstatat(dir_.get(), lock_name_.c_str(), &named, AT_SYMLINK_NOFOLLOW) == 0 &&
           ::fstat(fd, &held) == 0 && detail::same_inode(named, held) && held.st_nlink > 0;
  }

  static std::optional<long> read_holder(int fd) noexcept {
    char buffer[32] = {};
    const ::ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    if (n <= 0) {
      return std::nullopt;
    }
    long pid = 0;
    const auto [ptr, ec] = std::from_chars(buffer, buffer + n, pid);
    if (ec != std::errc() || ptr == buffer || pid <= 0) {
      return std::nullopt;
    }
    return pid;
  }

  std::filesystem::path table_;
  std::filesystem::path target_;
  std::filesystem::path lock_file_;
  std::string lock_name_;
  detail::UniqueFd dir_;
  detail::UniqueFd fd_;
  std::vector<std::filesystem::path> removed_;
};

}  // namespace qrecover::io
