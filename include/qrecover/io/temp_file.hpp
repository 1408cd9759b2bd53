// The temporary file a save writes next to its target, filled, flushed and synced before any
// rename; the steps of a save, with the test seam that stops one at each.
#pragma once

#include "qrecover/io/crc32.hpp"
#include "qrecover/io/file_error.hpp"
#include "qrecover/io/posix_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace qrecover::io {

/// The steps of write_file_atomically (and, up to `synced`, of backup_file), in order.
enum class SaveStep {
  temp_created,    ///< the temporary file exists, empty
  partly_written,  ///< the first half of the bytes is written
  written,         ///< all bytes written, not yet fsynced
  synced,          ///< the temporary file is fsynced and closed
  replacing,       ///< the name checked; the temporary is renamed over it next
  renamed,         ///< renamed over the target, directory not yet fsynced
  directory_synced,
};

/// Test seam: when set, called after each SaveStep, so that a test can throw or _exit there to
/// see what a crash at that point leaves on disk. Null (do nothing) in real programs; tests
/// that set it run the save in a forked child.
inline void (*save_step_hook)(SaveStep) = nullptr;

/// Test seam: when set, called instead of renameat2(2) by every save, so that a test can take
/// the path of a file system without RENAME_EXCHANGE (return -1 with errno EINVAL). Null in
/// real programs.
inline int (*renameat2_hook)(int from_dir, const char* from, int to_dir, const char* to,
                             unsigned flags) = nullptr;

namespace detail {

inline void reached(SaveStep step) {
  if (save_step_hook != nullptr) {
    save_step_hook(step);
  }
}

/// The start of the name of every temporary file for `target`: ".NAME.tmp.", followed by the
/// saver's pid, '.' and a counter. A NAME over 200 bytes is cut to 191 and tagged with the
/// CRC-32 of the whole name, so that a name near the file system's 255-byte limit still has room
/// for its temporaries, and two names that share their first 200 bytes never share them.
inline std::string temp_name_prefix(const std::filesystem::path& target) {
  const std::string name = target.filename().string();
  constexpr std::size_t kept = 200;
  if (name.size() <= kept) {
    return fmt::format(".{}.tmp.", name);
  }
  return fmt::format(".{}~{:08x}.tmp.", name.substr(0, kept - 9), crc32(name));
}

/// A temporary file in the same directory as `target` (rename only works within one file
/// system). The name starts with '.' and holds the pid and a counter, so concurrent savers
/// never share one; O_EXCL makes sure an existing file is never reused.
class TempFile {
public:
  /// `untouched` ends every error message: what became of the file being replaced.
  TempFile(const std::filesystem::path& target, const std::filesystem::path& reported_file,
           std::string_view untouched)
      : TempFile(AT_FDCWD, target, reported_file, untouched) {}
  /// In the directory open as `dir_fd` (which outlives this object; AT_FDCWD: the folder of
  /// `target`), whose path `target` names the file in.
  TempFile(int dir_fd, const std::filesystem::path& target,
           const std::filesystem::path& reported_file, std::string_view untouched)
      : dir_fd_(dir_fd) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path dir = directory_of(target);
    int last_error = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const std::string leaf = fmt::format("{}{}.{}", temp_name_prefix(target),
                                           static_cast<long>(::getpid()), counter.fetch_add(1));
      path_ = dir / leaf;
      name_ = dir_fd == AT_FDCWD ? path_.string() : leaf;
      // 0666 lets the umask decide, as for any newly created file.
      const int fd = off_standard_streams(
          ::openat(dir_fd, name_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666));
      struct ::stat status {};
      if (fd >= 0 && ::fstat(fd, &status) == 0) {
        fd_.reset(fd);
        identity_ = identity_from(status);
        return;
      }
      last_error = errno;
      if (fd >= 0) {
        ::close(fd);
        (void)::unlinkat(dir_fd, name_.c_str(), 0);
        break;
      }
      if (last_error != EEXIST) {
        break;
      }
    }
    path_.clear();
    throw FileError(reported_file, 0,
                    fmt::format("cannot create a temporary file in directory '{}': {}; {}",
                                dir.string(), errno_text(last_error), untouched));
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    fd_.close();
    if (!path_.empty()) {
      ::unlinkat(dir_fd_, name_.c_str(), 0);
    }
  }
  int fd() const noexcept { return fd_.get(); }
  int close() noexcept { return fd_.close(); }
  /// Its path, for messages and for callers that work with paths.
  const std::filesystem::path& path() const noexcept { return path_; }
  /// Its name in the directory it was created through (its path when that is AT_FDCWD).
  const char* name() const noexcept { return name_.c_str(); }
  /// The file created (its device and inode): what the target holds once this is renamed.
  const FileIdentity& identity() const noexcept { return identity_; }
  /// The file now lives under another name: do not remove it.
  void release() noexcept { path_.clear(); }

private:
  int dir_fd_;
  std::filesystem::path path_;
  std::string name_;
  FileIdentity identity_;
  UniqueFd fd_;
};

/// Fills `temp` by `write(fd)` (which returns 0 or an errno value), then flushes it to the
/// device and closes it; on failure names the step and the reason.
template <class Write>
void fill_temp_file_with(TempFile& temp, Write&& write, const struct ::stat* keep,
                         const std::filesystem::path& reported_file, std::string_view untouched) {
  auto fail = [&](std::string_view step, int error) {
    throw FileError(reported_file, 0,
                    fmt::format("cannot {} temporary file '{}': {}; {}", step, temp.path().string(),
                                errno_text(error), untouched));
  };
  reached(SaveStep::temp_created);
  // The file being replaced keeps its owner, group and permission bits (less setuid and
  // setgid, which a rewritten file must not carry): root saving another user's table must not
  // take it from its owner. What cannot be kept is refused before the rename. `keep`: the
  // status of the file replaced (null: a new file, the umask decides).
  struct ::stat temp_status {};
  if (keep != nullptr && ::fstat(temp.fd(), &temp_status) == 0) {
    if ((temp_status.st_uid != keep->st_uid || temp_status.st_gid != keep->st_gid) &&
        ::fchown(temp.fd(), keep->st_uid, keep->st_gid) != 0) {
      fail(fmt::format("give the owner (uid {}, gid {}) of the file it replaces to",
                       static_cast<long>(keep->st_uid), static_cast<long>(keep->st_gid)),
           errno);
    }
    if (::fchmod(temp.fd(), keep->st_mode & 01777) != 0) {
      fail("give the permissions of the file it replaces to", errno);
    }
  }
  if (const int error = write(temp.fd()); error != 0) {
    fail("write", error);
  }
  reached(SaveStep::written);
  if (::fsync(temp.fd()) != 0) {
    fail("flush (fsync)", errno);
  }
  if (temp.close() != 0) {
    fail("close", errno);
  }
  reached(SaveStep::synced);
}

/// The same with `bytes`, in two writes so that a test can stop a save between them (SaveStep).
inline void fill_temp_file(TempFile& temp, std::string_view bytes, const struct ::stat* keep,
                           const std::filesystem::path& reported_file, std::string_view untouched) {
  const auto write = [&](int fd) {
    const std::size_t half = bytes.size() / 2;
    if (const int error = write_all(fd, bytes.substr(0, half)); error != 0) {
      return error;
    }
    reached(SaveStep::partly_written);
    return write_all(fd, bytes.substr(half));
  };
  fill_temp_file_with(temp, write, keep, reported_file, untouched);
}

/// Makes a rename or link in the directory `dir` (open as `dir_fd`, or -1 when it could not be
/// opened, errno then set) durable. File systems that cannot sync a directory answer EINVAL;
/// there is nothing more to do on them.
inline void sync_directory_fd(int dir_fd, const std::filesystem::path& dir,
                              const std::filesystem::path& reported_file,
                              std::string_view what_happened) {
  const int error = dir_fd < 0 ? errno : ::fsync(dir_fd) != 0 ? errno : 0;
  if (error != 0 && error != EINVAL) {
    throw FileError(reported_file, 0,
                    fmt::format("{}, but syncing directory '{}' failed: {}; the new contents are "
                                "in place but may not survive a power cut",
                                what_happened, dir.string(), errno_text(error)));
  }
}

/// The same for a directory named by its path.
inline void sync_directory(const std::filesystem::path& dir,
                           const std::filesystem::path& reported_file,
                           std::string_view what_happened) {
  const UniqueFd dir_fd(open_directory(dir));
  sync_directory_fd(dir_fd.get(), dir, reported_file, what_happened);
}

}  // namespace detail

}  // namespace qrecover::io
