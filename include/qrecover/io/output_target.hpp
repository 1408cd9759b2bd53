// What may be an output (a regular file, a new name, or a stream), whether two paths are one file,
// and the check, before hours of work, that an output's folder takes a file.
#pragma once

#include "qrecover/io/file_error.hpp"
#include "qrecover/io/posix_file.hpp"
#include "qrecover/io/temp_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace qrecover::io {

/// What an output path names once its symbolic links are followed.
enum class OutputTarget {
  file,             ///< a regular file, or none yet: replaced (created) atomically
  standard_output,  ///< this process's standard output (e.g. /dev/stdout): written through
  standard_error,   ///< this process's standard error: written through
  null_device,      ///< the null device (/dev/null): nothing to write
};

/// The first word of every table file (table_writer.hpp); an output must not replace one.
inline constexpr std::string_view table_file_magic = "qrecover-qtable";

/// The side file that TableLock locks for `table` (table_lock.hpp): its name, links followed,
/// and ".lock".
inline std::filesystem::path lock_file_for(const std::filesystem::path& table) {
  const std::filesystem::path target = detail::resolve_link(table);
  return std::filesystem::path(target.string() + ".lock");
}

namespace detail {

/// Whether a regular `file` starts with the table files' first word.
inline bool is_table_file(const std::filesystem::path& file) {
  UniqueFd fd(off_standard_streams(
      ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK | O_NOFOLLOW)));
  char start[table_file_magic.size()] = {};
  return fd.get() >= 0 &&
         ::pread(fd.get(), start, sizeof start, 0) == static_cast<::ssize_t>(sizeof start) &&
         std::string_view(start, sizeof start) == table_file_magic;
}

/// Whether a trainer holds the lock of a table at `file` (which need not exist yet: a trainer
/// saves first after its first episode). Only a regular lock file is opened.
inline bool is_locked_table(const std::filesystem::path& file) {
  const std::filesystem::path lock = lock_file_for(file);
  struct ::stat status {};
  if (::lstat(lock.c_str(), &status) != 0 || !S_ISREG(status.st_mode)) {
    return false;
  }
  UniqueFd fd(off_standard_streams(
      ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK | O_NOFOLLOW)));
  if (fd.get() < 0 || ::flock(fd.get(), LOCK_SH | LOCK_NB) == 0) {
    return false;  // closing the descriptor releases the shared lock just taken
  }
  return errno == EWOULDBLOCK;
}

}  // namespace detail

/// The one rule for what may be an output: a regular file or a new name; with `streams`, also
/// this process's standard output or error and the null device (no rename can replace those,
/// and writing through them is what the user meant). Anything else that exists (a directory, a
/// FIFO, another device, a socket) is refused with a FileError naming what it is: an atomic
/// save would have replaced a device node with a regular file.
inline OutputTarget output_target(const std::filesystem::path& file, bool streams) {
  struct ::stat status {};
  if (streams && detail::is_locked_table(file)) {
    throw FileError(file, 0,
                    fmt::format("is the table file of a trainer that runs (its lock file '{}' is "
                                "locked): refusing to replace it",
                                lock_file_for(file).string()));
  }
  if (::stat(file.c_str(), &status) != 0) {
    const int error = errno;
    if (error == ENOENT) {
      return OutputTarget::file;  // a new file; a missing folder is reported when creating it
    }
    if (error == ENOTDIR) {
      throw FileError(
          file, 0,
          fmt::format("a part of the path is a file, not a folder: {}", detail::errno_text(error)));
    }
    throw FileError(file, 0, fmt::format("cannot look at it: {}", detail::errno_text(error)));
  }
  if (streams) {
    struct ::stat stream {};
    if (::fstat(STDOUT_FILENO, &stream) == 0 && detail::same_inode(stream, status)) {
      return OutputTarget::standard_output;
    }
    if (::fstat(STDERR_FILENO, &stream) == 0 && detail::same_inode(stream, status)) {
      return OutputTarget::standard_error;
    }
    struct ::stat null {};
    if (S_ISCHR(status.st_mode) && ::stat("/dev/null", &null) == 0 && S_ISCHR(null.st_mode) &&
        status.st_rdev == null.st_rdev) {
      return OutputTarget::null_device;
    }
  }
  if (S_ISREG(status.st_mode)) {
    if (streams && detail::is_table_file(file)) {
      throw FileError(file, 0,
                      "is a qrecover table file: refusing to replace it with another output "
                      "(move it away first if it is not needed)");
    }
    return OutputTarget::file;
  }
  throw FileError(
      file, 0,
      fmt::format("is {}, not a regular file: refusing to replace it{}",
                  detail::kind_of(status.st_mode),
                  streams ? " (an output is a regular file, /dev/null, or this program's standard "
                            "output or error)"
                          : ""));
}

/// Whether two paths name one file: the same inode (the same path spelt another way, a hard
/// link, a symbolic link), or, when neither exists yet, the same name once links are followed.
/// Two outputs that are one file would destroy each other.
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  struct ::stat sa {};
  struct ::stat sb {};
  const bool a_exists = ::stat(a.c_str(), &sa) == 0;
  const bool b_exists = ::stat(b.c_str(), &sb) == 0;
  if (a_exists || b_exists) {
    return a_exists && b_exists && detail::same_inode(sa, sb);
  }
  const auto where = [](const std::filesystem::path& p) {
    std::error_code ec;
    const std::filesystem::path resolved = detail::resolve_link(p);
    std::filesystem::path full = std::filesystem::weakly_canonical(resolved, ec);
    return ec ? std::filesystem::absolute(resolved, ec).lexically_normal() : full;
  };
  return where(a) == where(b);
}

namespace detail {
/// How an error ends, by what became of the file being replaced: never "unchanged" of a file
/// that was not there.
inline std::string_view untouched_note(const std::filesystem::path& target) {
  struct ::stat status {};
  return ::stat(target.c_str(), &status) == 0 ? "the existing file is unchanged"
                                              : "nothing was written";
}
}  // namespace detail

/// Before hours of work, not after: checks that `file` can be an output (output_target) and
/// that its folder takes a temporary file of `bytes` bytes (created, written, fsynced and
/// removed), so that an unwritable or read-only folder, a full disk or an over-long name is
/// reported now, with the system's reason. A stream (with `streams`) needs no check.
inline void probe_output(const std::filesystem::path& file, bool streams, std::size_t bytes) {
  if (output_target(file, streams) != OutputTarget::file) {
    return;
  }
  const std::filesystem::path target = detail::resolve_link(file);
  const std::string_view untouched = detail::untouched_note(target);
  detail::TempFile temp(target, file, untouched);
  const std::string zeros(std::min<std::size_t>(bytes, std::size_t{1} << 20), '\0');
  for (std::size_t left = bytes; left > 0;) {
    const std::size_t n = std::min(left, zeros.size());
    if (const int error = detail::write_all(temp.fd(), std::string_view(zeros).substr(0, n));
        error != 0) {
      throw FileError(file, 0,
                      fmt::format("cannot write a {}-byte test file in its folder: {}; {}", bytes,
                                  detail::errno_text(error), untouched));
    }
    left -= n;
  }
  if (::fsync(temp.fd()) != 0) {
    const int error = errno;
    throw FileError(file, 0,
                    fmt::format("cannot flush a test file in its folder: {}; {}",
                                detail::errno_text(error), untouched));
  }
}

}  // namespace qrecover::io
