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

/// Keeps a copy of `file` under a name no other file has: FILE.bak, or FILE.bak.1, .2, ... when
/// that exists, so an earlier backup is never overwritten. `file` itself is left in place (it is
/// replaced only by the next save). The copy is made atomically, like write_file_atomically.
/// Returns the backup's path.
inline std::filesystem::path backup_file(const std::filesystem::path& file) {
  const std::string bytes = read_file(file, std::string::npos / 2);
  const std::filesystem::path target = detail::resolve_link(file);
  detail::TempFile temp(target, file, "the file is unchanged");
  detail::fill_temp_file(temp, bytes, target.string(), file, "the file is unchanged");
  for (int n = 0; n < max_backups; ++n) {
    const std::filesystem::path backup = backup_name(target, n);
    // link() never replaces an existing name: that makes "first free name" race-free.
    if (::link(temp.path().c_str(), backup.c_str()) == 0) {
      // `temp` is removed by its destructor; the backup keeps the data.
      detail::sync_directory(detail::directory_of(target), file,
                             fmt::format("backed up to '{}'", backup.string()));
      return backup;
    }
    const int error = errno;
    if (error == EEXIST) {
      continue;
    }
    if (error == EPERM || error == EOPNOTSUPP) {  // no hard links here: fall back to rename
      struct ::stat existing {};
      if (::lstat(backup.c_str(), &existing) == 0) {
        continue;
      }
      if (::rename(temp.path().c_str(), backup.c_str()) == 0) {
        temp.release();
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
