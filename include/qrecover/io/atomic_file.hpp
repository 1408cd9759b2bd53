// Files that are replaced whole or not at all.
//
// write_file_atomically() writes a temporary file next to the target, flushes and fsyncs it,
// renames it over the target and fsyncs the directory. rename() is atomic on POSIX file
// systems, so at any instant (a kill, a power cut after the fsyncs) the target holds either
// its old bytes or the new ones. On any error the target is untouched, the temporary file
// is removed and a FileError names the file and the system's reason. POSIX only.
//
// SaveTarget is the file a save replaces, fixed once: its directory held open and the file its
// name held. A save through it replaces that very file or is refused; a name swapped for a link
// or another file in the meantime is never followed nor replaced (see SaveTarget::replace).
//
// The pieces it is made of, each in its own header (all included here): FileError
// (file_error.hpp), the POSIX helpers (posix_file.hpp), the temporary file and the save steps
// (temp_file.hpp), what may be an output (output_target.hpp), reading a whole file (read_file.hpp).
#pragma once

#include "qrecover/io/file_error.hpp"
#include "qrecover/io/output_target.hpp"
#include "qrecover/io/posix_file.hpp"
#include "qrecover/io/read_file.hpp"
#include "qrecover/io/temp_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace qrecover::io {

namespace detail {

#if defined(__linux__) && defined(RENAME_EXCHANGE)
inline constexpr unsigned rename_exchange = static_cast<unsigned>(RENAME_EXCHANGE);
inline constexpr unsigned rename_noreplace = static_cast<unsigned>(RENAME_NOREPLACE);
#else
inline constexpr unsigned rename_exchange = 2;  // never reaches the system: see rename_with
inline constexpr unsigned rename_noreplace = 1;
#endif

/// renameat2(2) (or the test seam renameat2_hook); -1 with EINVAL where there is none.
inline int rename_with(int dir_fd, const char* from, const char* to, unsigned flags) noexcept {
  if (renameat2_hook != nullptr) {
    return renameat2_hook(dir_fd, from, dir_fd, to, flags);
  }
#if defined(__linux__) && defined(RENAME_EXCHANGE)
  return ::renameat2(dir_fd, from, dir_fd, to, flags);
#else
  (void)dir_fd, (void)from, (void)to, (void)flags;
  errno = EINVAL;
  return -1;
#endif
}

/// The file system (or kernel) has no such rename: the check-then-rename fallback is used.
inline bool no_rename_flags(int error) noexcept { return error == EINVAL || error == ENOSYS; }

}  // namespace detail

/// The file a program saves into, fixed when this is made: the folder of `file` (its symbolic
/// links followed once, now) held open, the file's name in it, and which file (device and
/// inode) that name holds, or none yet. Every replace() writes into that folder, even if a
/// component of its path is later replaced by a symbolic link, and replaces that very file: a
/// name swapped meanwhile for a link, another file or none is refused, never followed.
class SaveTarget {
public:
  /// `file` must be a regular file or a new name (output_target). `lost` ends a refusal's
  /// message: what the caller loses by it.
  explicit SaveTarget(std::filesystem::path file, std::string lost = "nothing was written")
      : file_(std::move(file)), target_(detail::resolve_link(file_)), lost_(std::move(lost)) {
    (void)output_target(file_, false);
    hold(detail::open_directory(detail::directory_of(target_)));
  }
  /// The same in a folder already open as `dir_fd` (duplicated; TableLock's), where `target`
  /// is `file` with its links followed.
  SaveTarget(std::filesystem::path file, std::filesystem::path target, int dir_fd, std::string lost)
      : file_(std::move(file)), target_(std::move(target)), lost_(std::move(lost)) {
    (void)output_target(file_, false);
    hold(::fcntl(dir_fd, F_DUPFD_CLOEXEC, STDERR_FILENO + 1));
  }

  /// Throws FileError naming the file unless its name still holds the file this target holds
  /// (what replace() checks first): for a caller that checks before it works.
  void require_unchanged() const {
    const std::optional<detail::FileIdentity> found =
        detail::identity_at(dir_.get(), name_.c_str());
    if (found != expected_) {
      refuse(describe(found, name_.c_str()));
    }
  }

  /// Replaces the file with `bytes`, atomically and durably (write_file_atomically). Where the
  /// file system has renameat2, the new file is exchanged with the name (RENAME_EXCHANGE), then
  /// what came out is looked at: not the file held (a link, another file swapped in up to the
  /// very last instant) is exchanged back, so the name holds what was swapped in, untouched,
  /// and the save is refused. A new file is renamed only if the name is still free
  /// (RENAME_NOREPLACE). Without renameat2 (EINVAL, e.g. some network file systems) the name
  /// is checked, then renamed over: a swap in between is replaced (never written through).
  void replace(std::string_view bytes) {
    struct ::stat old_status {};
    const bool existed =
        ::fstatat(dir_.get(), name_.c_str(), &old_status, AT_SYMLINK_NOFOLLOW) == 0;
    const std::optional<detail::FileIdentity> found =
        existed ? std::optional(detail::identity_from(old_status)) : std::nullopt;
    if (found != expected_) {
      refuse(describe(found, name_.c_str()));
    }
    const std::string_view untouched =
        expected_ ? "the existing file is unchanged" : "nothing was written";
    detail::TempFile temp(dir_.get(), target_, file_, untouched);
    detail::fill_temp_file(temp, bytes, existed ? &old_status : nullptr, file_, untouched);
    detail::reached(SaveStep::replacing);
    rename_into_place(temp, untouched);
    expected_ = temp.identity();
    temp.release();
    detail::reached(SaveStep::renamed);
    detail::sync_directory_fd(dir_.get(), detail::directory_of(target_), file_, "saved");
    detail::reached(SaveStep::directory_synced);
  }

  /// The file as it was given.
  const std::filesystem::path& file() const noexcept { return file_; }
  /// The file, its links followed when this was made: where saves go.
  const std::filesystem::path& target() const noexcept { return target_; }
  /// The folder held open.
  int directory_fd() const noexcept { return dir_.get(); }

private:
  void hold(int dir_fd) {
    dir_.reset(dir_fd);
    if (dir_fd < 0) {
      const int error = errno;
      throw FileError(file_, 0,
                      fmt::format("cannot open its directory '{}': {}; {}",
                                  detail::directory_of(target_).string(), detail::errno_text(error),
                                  detail::untouched_note(target_)));
    }
    name_ = target_.filename().string();
    expected_ = detail::identity_at(dir_fd, name_.c_str());
  }

  void rename_into_place(detail::TempFile& temp, std::string_view untouched) {
    const int dir = dir_.get();
    const auto fail = [&](int error) {
      throw FileError(file_, 0,
                      fmt::format("cannot rename temporary file '{}' over it: {}; {}",
                                  temp.path().string(), detail::errno_text(error), untouched));
    };
    const unsigned flags = expected_ ? detail::rename_exchange : detail::rename_noreplace;
    if (detail::rename_with(dir, temp.name(), name_.c_str(), flags) != 0) {
      const int error = errno;
      if (!expected_ && error == EEXIST) {
        refuse(describe(detail::identity_at(dir, name_.c_str()), name_.c_str()));
      }
      if (expected_ && error == ENOENT) {
        refuse(describe(std::nullopt, name_.c_str()));
      }
      if (!detail::no_rename_flags(error)) {
        fail(error);
      }
      require_unchanged();  // the fallback: checked, then renamed over
      if (::renameat(dir, temp.name(), dir, name_.c_str()) != 0) {
        fail(errno);
      }
      return;
    }
    if (!expected_) {
      return;
    }
    // Exchanged: the temporary's name now holds what the name held an instant ago.
    const std::optional<detail::FileIdentity> out = detail::identity_at(dir, temp.name());
    if (out == expected_) {
      if (::unlinkat(dir, temp.name(), 0) != 0) {  // the old file, under the temporary's name
        const int error = errno;
        expected_ = temp.identity();
        temp.release();
        throw FileError(file_, 0,
                        fmt::format("saved, but cannot remove the old file, now named '{}': {}",
                                    temp.path().string(), detail::errno_text(error)));
      }
      return;
    }
    const std::string what = describe(out, temp.name());
    if (detail::rename_with(dir, temp.name(), name_.c_str(), detail::rename_exchange) != 0) {
      const int error = errno;
      temp.release();  // it holds what was swapped in: remove nothing of the user's
      throw FileError(file_, 0,
                      fmt::format("{} while this program saved it, and putting it back failed: "
                                  "{}; it is now named '{}', the name holds the new table",
                                  what, detail::errno_text(error), temp.path().string()));
    }
    refuse(what);  // the temporary, our new file again, is removed by its destructor
  }

  /// How the file held differs from `found`, the file named `name` (in the folder) holds.
  std::string describe(const std::optional<detail::FileIdentity>& found, const char* name) const {
    if (!found) {
      return "was removed";
    }
    if (found->link) {
      char link[4096] = {};
      const ::ssize_t n = ::readlinkat(dir_.get(), name, link, sizeof link - 1);
      return fmt::format("was replaced by a symbolic link to '{}'",
                         n > 0 ? std::string(link, static_cast<std::size_t>(n)) : "?");
    }
    return expected_ ? "was replaced by another file" : "was created by another program";
  }

  [[noreturn]] void refuse(const std::string& what) const {
    throw FileError(file_, 0,
                    fmt::format("{} since this program opened or last saved it: refusing to save "
                                "over it; {}",
                                what, lost_));
  }

  std::filesystem::path file_;
  std::filesystem::path target_;
  std::string lost_;
  detail::UniqueFd dir_;
  std::string name_;
  std::optional<detail::FileIdentity> expected_;  ///< what the name held when opened or saved
};

/// Replaces `file` with `bytes` atomically and durably (see the top of this header); a file
/// that exists must be a regular file (output_target). Throws FileError; then `file` is exactly
/// as it was.
inline void write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
  SaveTarget(file).replace(bytes);
}

/// An output a user names (a CSV, a JSON report): atomically replaced like
/// write_file_atomically, or written through when it is this process's standard output or error,
/// or dropped when it is the null device (see output_target).
inline void write_output_file(const std::filesystem::path& file, std::string_view bytes) {
  const OutputTarget where = output_target(file, true);
  if (where == OutputTarget::null_device) {
    return;
  }
  if (where == OutputTarget::file) {
    write_file_atomically(file, bytes);
    return;
  }
  const bool out = where == OutputTarget::standard_output;
  std::fflush(out ? stdout : stderr);  // keep the order of what was printed before
  if (const int error = detail::write_all(out ? STDOUT_FILENO : STDERR_FILENO, bytes); error != 0) {
    throw FileError(file, 0, fmt::format("cannot write: {}", detail::errno_text(error)));
  }
}

/// The name of backup `n` of `file` (links followed): FILE.bak, then FILE.bak.1, .2, ...
inline std::filesystem::path backup_name(const std::filesystem::path& file, int n) {
  const std::string target = detail::resolve_link(file).string();
  return n == 0 ? std::filesystem::path(target + ".bak")
                : std::filesystem::path(fmt::format("{}.bak.{}", target, n));
}

/// How many backups of one file may exist before backup_file gives up.
inline constexpr int max_backups = 1000;

/// The name backup_file would give a backup of `file` now: the first backup_name not taken.
/// An output must not be it, however it is spelt (an output would destroy the backup).
inline std::filesystem::path next_backup_name(const std::filesystem::path& file) {
  for (int n = 0; n < max_backups; ++n) {
    struct ::stat existing {};
    if (::lstat(backup_name(file, n).c_str(), &existing) != 0) {
      return backup_name(file, n);
    }
  }
  return backup_name(file, max_backups);
}

namespace detail {

/// Copies what `from` holds into `to` through a fixed buffer (never the whole file in memory);
/// 0 or the errno value of the read or write that failed.
inline int copy_fd(int from, int to) noexcept {
  char buffer[65536];
  for (;;) {
    const ::ssize_t n = ::read(from, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      return n < 0 ? errno : 0;
    }
    if (const int error = write_all(to, std::string_view(buffer, static_cast<std::size_t>(n)));
        error != 0) {
      return error;
    }
  }
}

}  // namespace detail

/// Keeps `file` under a name no other file has: FILE.bak, or FILE.bak.1, .2, ... when that
/// exists, so an earlier backup is never overwritten. `file` itself is left in place (it is
/// replaced only by the next save, atomically: a new file renamed over the name, so the backup
/// keeps the old one). The backup is a hard link to the file, so a table of any size is kept
/// without reading it; where there are no hard links, a copy made like write_file_atomically
/// (streamed, never held in memory). Returns the backup's path.
inline std::filesystem::path backup_file(const std::filesystem::path& file) {
  // Regular, and of a size that may be a table: a device or a FIFO is refused unopened.
  const detail::OpenedFile opened = detail::open_regular_file(file, std::string::npos / 2);
  const std::filesystem::path target = detail::resolve_link(file);
  std::optional<detail::TempFile> copy;  // made only where the file itself cannot be linked
  for (int n = 0; n < max_backups; ++n) {
    const std::filesystem::path backup = backup_name(target, n);
    const std::filesystem::path& from = copy ? copy->path() : target;
    // link() never replaces an existing name: that makes "first free name" race-free.
    if (::link(from.c_str(), backup.c_str()) == 0) {
      // A copy is removed by its destructor; the backup keeps the data.
      detail::sync_directory(detail::directory_of(target), file,
                             fmt::format("backed up to '{}'", backup.string()));
      return backup;
    }
    const int error = errno;
    if (error == EEXIST) {
      continue;
    }
    // No hard links here (or none to a file of another owner, fs.protected_hardlinks).
    const bool no_link = error == EPERM || error == EOPNOTSUPP;
    if (no_link && !copy) {
      copy.emplace(target, file, "the file is unchanged");
      struct ::stat keep {};
      const bool kept = ::fstat(opened.fd.get(), &keep) == 0;
      detail::fill_temp_file_with(
          *copy, [&](int fd) { return detail::copy_fd(opened.fd.get(), fd); },
          kept ? &keep : nullptr, file, "the file is unchanged");
      --n;  // the same name again, now linking the copy
      continue;
    }
    if (no_link) {  // the copy cannot be linked either: renamed, if the name is still free
      struct ::stat existing {};
      if (::lstat(backup.c_str(), &existing) == 0) {
        continue;
      }
      if (::rename(copy->path().c_str(), backup.c_str()) == 0) {
        copy->release();
        detail::sync_directory(detail::directory_of(target), file,
                               fmt::format("backed up to '{}'", backup.string()));
        return backup;
      }
    }
    throw FileError(
        file, 0,
        fmt::format("cannot create backup '{}': {}", backup.string(), detail::errno_text(errno)));
  }
  throw FileError(file, 0,
                  fmt::format("cannot create a backup: {}.bak and {}.bak.1 .. .{} all exist",
                              target.string(), target.string(), max_backups - 1));
}

}  // namespace qrecover::io
