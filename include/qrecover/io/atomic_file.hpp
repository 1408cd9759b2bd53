// Files that are replaced whole or not at all.
//
// write_file_atomically() writes a temporary file next to the target, flushes and fsyncs it,
// renames it over the target and fsyncs the directory. rename() is atomic on POSIX file
// systems, so at any instant (a kill, a power cut after the fsyncs) the target holds either
// its old bytes or the new ones. On any error the target is untouched, the temporary file
// is removed and a FileError names the file and the system's reason. POSIX only.
#pragma once

#include "qrecover/error.hpp"

#include <fmt/format.h>

#if !defined(__unix__) && !defined(__APPLE__)
#error "qrecover/io needs POSIX (open, fsync, rename, link): qrecover targets POSIX robots"
#endif

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace qrecover::io {

/// A file could not be read, written or understood. what() is "FILE:LINE: cause", or
/// "FILE: cause" when no single line is at fault (line() == 0).
class FileError : public Error {
public:
  FileError(std::filesystem::path file, std::size_t line, std::string cause)
      : Error(describe(file, line, cause)),
        file_(std::move(file)),
        line_(line),
        cause_(std::move(cause)) {}

  const std::filesystem::path& file() const noexcept { return file_; }
  /// 1-based line number, 0 when the error is not about one line.
  std::size_t line() const noexcept { return line_; }
  /// The message without the file and line.
  const std::string& cause() const noexcept { return cause_; }

private:
  static std::string describe(const std::filesystem::path& file, std::size_t line,
                              const std::string& cause) {
    return line == 0 ? fmt::format("{}: {}", file.string(), cause)
                     : fmt::format("{}:{}: {}", file.string(), line, cause);
  }
  std::filesystem::path file_;
  std::size_t line_;
  std::string cause_;
};

/// The steps of write_file_atomically (and, up to `synced`, of backup_file), in order.
enum class SaveStep {
  temp_created,    ///< the temporary file exists, empty
  partly_written,  ///< the first half of the bytes is written
  written,         ///< all bytes written, not yet fsynced
  synced,          ///< the temporary file is fsynced and closed
  renamed,         ///< renamed over the target, directory not yet fsynced
  directory_synced,
};

/// Test seam: when set, called after each SaveStep, so that a test can throw or _exit there to
/// see what a crash at that point leaves on disk. Null (do nothing) in real programs; tests
/// that set it run the save in a forked child.
inline void (*save_step_hook)(SaveStep) = nullptr;

namespace detail {

inline void reached(SaveStep step) {
  if (save_step_hook != nullptr) {
    save_step_hook(step);
  }
}

inline std::string errno_text(int error) {
  return fmt::format("{} (errno {})", std::generic_category().message(error), error);
}

inline std::filesystem::path directory_of(const std::filesystem::path& file) {
  return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

/// The file a path names once its symbolic links are followed, even when the last one is
/// dangling (the file it names does not exist yet): writing there keeps the link. A path that
/// is not a link is returned as it is; a loop ends after 40 links and is left to open() to
/// report (ELOOP).
inline std::filesystem::path resolve_link(const std::filesystem::path& file) {
  std::filesystem::path p = file;
  for (int hop = 0; hop < 40; ++hop) {
    struct ::stat status {};
    if (::lstat(p.c_str(), &status) != 0 || !S_ISLNK(status.st_mode)) {
      return p;
    }
    std::error_code ec;
    const std::filesystem::path target = std::filesystem::read_symlink(p, ec);
    if (ec) {
      return p;
    }
    p = target.is_absolute() ? target : directory_of(p) / target;
  }
  return p;
}

class UniqueFd {
public:
  explicit UniqueFd(int fd = -1) noexcept : fd_(fd) {}
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    reset(other.release());
    return *this;
  }
  ~UniqueFd() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  /// Takes ownership of `fd`, closing the descriptor held before.
  void reset(int fd) noexcept {
    close();
    fd_ = fd;
  }
  int get() const noexcept { return fd_; }
  /// Gives up ownership: the caller closes the descriptor.
  int release() noexcept { return std::exchange(fd_, -1); }
  /// Closes now and reports close()'s result (it can carry a deferred write error).
  int close() noexcept {
    const int fd = std::exchange(fd_, -1);
    return fd >= 0 ? ::close(fd) : 0;
  }

private:
  int fd_;
};

inline int write_all(int fd, std::string_view bytes) noexcept {
  while (!bytes.empty()) {
    const ::ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return errno;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

/// The start of the name of every temporary file for `target`: ".NAME.tmp.", followed by the
/// saver's pid, '.' and a counter. NAME is cut to 200 bytes so that a target name near the
/// file system's 255-byte limit still has room for its temporaries.
inline std::string temp_name_prefix(const std::filesystem::path& target) {
  return fmt::format(".{}.tmp.", target.filename().string().substr(0, 200));
}

/// A temporary file in the same directory as `target` (rename only works within one file
/// system). The name starts with '.' and holds the pid and a counter, so concurrent savers
/// never share one; O_EXCL makes sure an existing file is never reused.
class TempFile {
public:
  /// `untouched` ends every error message: what became of the file being replaced.
  TempFile(const std::filesystem::path& target, const std::filesystem::path& reported_file,
           std::string_view untouched) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path dir = directory_of(target);
    int last_error = 0;
    for (int attempt = 0; attempt < 100; ++attempt) {
      path_ = dir / fmt::format("{}{}.{}", temp_name_prefix(target), static_cast<long>(::getpid()),
                                counter.fetch_add(1));
      // 0666 lets the umask decide, as for any newly created file.
      const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd >= 0) {
        fd_.reset(fd);
        return;
      }
      last_error = errno;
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
      ::unlink(path_.c_str());
    }
  }
  int fd() const noexcept { return fd_.get(); }
  int close() noexcept { return fd_.close(); }
  const std::filesystem::path& path() const noexcept { return path_; }
  /// The file now lives under another name: do not remove it.
  void release() noexcept { path_.clear(); }

private:
  std::filesystem::path path_;
  UniqueFd fd_;
};

/// Writes, flushes to the device and closes; on failure names the step and the reason.
inline void fill_temp_file(TempFile& temp, std::string_view bytes,
                           const std::string& permissions_from,
                           const std::filesystem::path& reported_file, std::string_view untouched) {
  auto fail = [&](std::string_view step, int error) {
    throw FileError(reported_file, 0,
                    fmt::format("cannot {} temporary file '{}': {}; {}", step, temp.path().string(),
                                errno_text(error), untouched));
  };
  reached(SaveStep::temp_created);
  // Keep the permissions of the file being replaced (best effort: a failure only means the
  // new file gets the default ones).
  struct ::stat old_status {};
  if (!permissions_from.empty() && ::stat(permissions_from.c_str(), &old_status) == 0) {
    (void)::fchmod(temp.fd(), old_status.st_mode & 07777);
  }
  // Two writes, so that a test can stop a save between them (see SaveStep).
  const std::size_t half = bytes.size() / 2;
  if (const int error = write_all(temp.fd(), bytes.substr(0, half)); error != 0) {
    fail("write", error);
  }
  reached(SaveStep::partly_written);
  if (const int error = write_all(temp.fd(), bytes.substr(half)); error != 0) {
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

/// Makes a rename or link in `dir` durable. File systems that cannot sync a directory
/// answer EINVAL; there is nothing more to do on them.
inline void sync_directory(const std::filesystem::path& dir,
                           const std::filesystem::path& reported_file,
                           std::string_view what_happened) {
  UniqueFd dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  int error = 0;
  if (dir_fd.get() < 0) {
    error = errno;
  } else if (::fsync(dir_fd.get()) != 0) {
    error = errno;
  }
  if (error != 0 && error != EINVAL) {
    throw FileError(reported_file, 0,
                    fmt::format("{}, but syncing directory '{}' failed: {}; the new contents are "
                                "in place but may not survive a power cut",
                                what_happened, dir.string(), errno_text(error)));
  }
}

}  // namespace detail

namespace detail {

/// "a FIFO", "a character device", ...: what a non-regular file is, for messages.
inline const char* kind_of(mode_t mode) noexcept {
  if (S_ISDIR(mode)) {
    return "a directory";
  }
  if (S_ISCHR(mode)) {
    return "a character device";
  }
  if (S_ISBLK(mode)) {
    return "a block device";
  }
  if (S_ISFIFO(mode)) {
    return "a FIFO (named pipe)";
  }
  if (S_ISSOCK(mode)) {
    return "a socket";
  }
  return S_ISLNK(mode) ? "a symbolic link" : "not a regular file";
}

inline bool same_inode(const struct ::stat& a, const struct ::stat& b) noexcept {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

/// An open regular file and its size. O_NONBLOCK: opening a FIFO must not wait for a writer
/// (it is refused right after, like every file that is not regular).
struct OpenedFile {
  UniqueFd fd;
  std::size_t size = 0;
};

inline OpenedFile open_regular_file(const std::filesystem::path& file, std::size_t max_bytes) {
  OpenedFile opened;
  opened.fd.reset(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
  if (opened.fd.get() < 0) {
    throw FileError(file, 0, fmt::format("cannot open: {}", errno_text(errno)));
  }
  struct ::stat status {};
  if (::fstat(opened.fd.get(), &status) != 0) {
    throw FileError(file, 0, fmt::format("cannot stat: {}", errno_text(errno)));
  }
  if (!S_ISREG(status.st_mode)) {
    throw FileError(file, 0, fmt::format("is {}, not a regular file", kind_of(status.st_mode)));
  }
  const auto size = static_cast<std::uintmax_t>(status.st_size);
  if (size > max_bytes) {
    throw FileError(file, 0, fmt::format("is {} bytes, larger than {} bytes", size, max_bytes));
  }
  opened.size = static_cast<std::size_t>(size);
  return opened;
}

/// Appends what `fd` has from where it is until `out` holds `limit` bytes: then stops when
/// `stop_at_limit`, and otherwise refuses a file that holds more (it grew after its size was
/// checked).
inline void read_at_most(int fd, const std::filesystem::path& file, std::size_t limit,
                         std::string& out, bool stop_at_limit) {
  char buffer[65536];
  for (;;) {
    const std::size_t want = stop_at_limit
                                 ? std::min(sizeof buffer, limit - std::min(limit, out.size()))
                                 : sizeof buffer;
    if (want == 0) {
      return;
    }
    const ::ssize_t n = ::read(fd, buffer, want);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      throw FileError(file, 0, fmt::format("cannot read: {}", errno_text(errno)));
    }
    if (n == 0) {
      return;
    }
    if (static_cast<std::size_t>(n) > limit - out.size()) {
      throw FileError(file, 0, fmt::format("holds more than {} bytes", limit));
    }
    out.append(buffer, static_cast<std::size_t>(n));
  }
}

}  // namespace detail

/// Reads a whole regular file of at most `max_bytes` (its size is checked before reading); a
/// directory, FIFO, device or socket is refused, naming what it is.
inline std::string read_file(const std::filesystem::path& file, std::size_t max_bytes) {
  detail::OpenedFile opened = detail::open_regular_file(file, max_bytes);
  std::string bytes;
  bytes.reserve(opened.size);
  detail::read_at_most(opened.fd.get(), file, max_bytes, bytes, false);
  return bytes;
}

/// What an output path names once its symbolic links are followed.
enum class OutputTarget {
  file,             ///< a regular file, or none yet: replaced (created) atomically
  standard_output,  ///< this process's standard output (e.g. /dev/stdout): written through
  standard_error,   ///< this process's standard error: written through
  null_device,      ///< the null device (/dev/null): nothing to write
};

/// The one rule for what may be an output: a regular file or a new name; with `streams`, also
/// this process's standard output or error and the null device (no rename can replace those,
/// and writing through them is what the user meant). Anything else that exists (a directory, a
/// FIFO, another device, a socket) is refused with a FileError naming what it is: an atomic
/// save would have replaced a device node with a regular file.
inline OutputTarget output_target(const std::filesystem::path& file, bool streams) {
  struct ::stat status {};
  if (::stat(file.c_str(), &status) != 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) {
      return OutputTarget::file;  // a new file; a missing folder is reported when creating it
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

/// Replaces `file` with `bytes` atomically and durably (see the top of this header); a file
/// that exists must be a regular file (output_target). Throws FileError; then `file` is exactly
/// as it was.
inline void write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
  (void)output_target(file, false);
  const std::filesystem::path target = detail::resolve_link(file);
  const std::string_view untouched = detail::untouched_note(target);
  detail::TempFile temp(target, file, untouched);
  detail::fill_temp_file(temp, bytes, target.string(), file, untouched);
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

/// Keeps a copy of `file` under a name no other file has: FILE.bak, or FILE.bak.1, .2, ... when
/// that exists, so an earlier backup is never overwritten. `file` itself is left in place (it is
/// replaced only by the next save). The copy is made atomically, like write_file_atomically.
/// Returns the backup's path.
inline std::filesystem::path backup_file(const std::filesystem::path& file) {
  const std::string bytes = read_file(file, std::string::npos / 2);
  const std::filesystem::path target = detail::resolve_link(file);
  constexpr int max_backups = 1000;
  detail::TempFile temp(target, file, "the file is unchanged");
  detail::fill_temp_file(temp, bytes, target.string(), file, "the file is unchanged");
  for (int n = 0; n < max_backups; ++n) {
    const std::filesystem::path backup =
        n == 0 ? std::filesystem::path(target.string() + ".bak")
               : std::filesystem::path(fmt::format("{}.bak.{}", target.string(), n));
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
