// Files that are replaced whole or not at all.
//
// write_file_atomically() writes a temporary file next to the target, flushes and fsyncs it,
// renames it over the target and fsyncs the directory. rename() is atomic on POSIX file
// systems, so at any instant (a kill, a power cut after the fsyncs) the target holds either
// its old bytes or the new ones. On any error the target is untouched, the temporary file
// is removed and a FileError names the file and the system's reason. POSIX only.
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

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace qrecover::io {

/// Replaces `file` with `bytes` atomically and durably (see the top of this header); a file
/// that exists must be a regular file (output_target). Throws FileError; then `file` is exactly
/// as it was.
inline void write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
  (void)output_target(file, false);
  const std::filesystem::path target = detail::resolve_link(file);
  const std::string_view untouched = detail::untouched_note(target);
  const std::optional<detail::FileIdentity> before = detail::identity_of(target);
  detail::TempFile temp(target, file, untouched);
  detail::fill_temp_file(temp, bytes, target.string(), file, untouched);
  // Swapped for a symbolic link (or another file) while it was written: the file resolved
  // above is no longer the one the name holds; replacing it would hide the swap.
  if (detail::identity_of(target) != before) {
    throw FileError(file, 0,
                    fmt::format("'{}' was replaced by another program while it was being saved; "
                                "refusing to save over it",
                                target.string()));
  }
  if (::rename(temp.path().c_str(), target.c_str()) != 0) {
    const int error = errno;
    throw FileError(file, 0,
                    fmt::format("cannot rename temporary file '{}' over it: {}; {}",
                                temp.path().string(), detail::errno_text(error), untouched));
  }
  temp.release();
  detail::reached(SaveStep::renamed);
  detail::sync_directory(detail::directory_of(target), file, "saved");
  detail::reached(SaveStep::directory_synced);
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
      detail::fill_temp_file_with(
          *copy, [&](int fd) { return detail::copy_fd(opened.fd.get(), fd); }, target.string(),
          file, "the file is unchanged");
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
