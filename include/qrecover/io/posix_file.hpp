// The POSIX pieces every file operation of qrecover/io shares: the system's reason as text, a
// descriptor that closes itself, whole writes, the folder of a path, symbolic links followed,
// what kind a file is.
#pragma once

#include <fmt/format.h>

#if !defined(__unix__) && !defined(__APPLE__)
#error "qrecover/io needs POSIX (open, fsync, rename, link): qrecover targets POSIX robots"
#endif

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace qrecover::io::detail {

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

/// Moves a descriptor just opened off 0-2: with a standard stream closed (`>&-`) open() would
/// give its number, and what the program prints would land in our file. Returns the new
/// descriptor (or -1 with errno set, the old one closed).
inline int off_standard_streams(int fd) noexcept {
  if (fd < 0 || fd > STDERR_FILENO) {
    return fd;
  }
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, STDERR_FILENO + 1);
  const int error = errno;
  ::close(fd);
  errno = error;
  return moved;
}

/// While alive, SIGXFSZ (a write past `ulimit -f`) is held back from this thread: the write
/// then fails with EFBIG and is reported naming the file, instead of the process being killed
/// with no message and its temporary file left behind. A signal so raised is taken back.
class HoldFileSizeSignal {
public:
  HoldFileSizeSignal() noexcept {
    sigemptyset(&file_size_);
    sigaddset(&file_size_, SIGXFSZ);
    sigset_t pending;
    was_pending_ = ::sigpending(&pending) == 0 && sigismember(&pending, SIGXFSZ) == 1;
    ::pthread_sigmask(SIG_BLOCK, &file_size_, &previous_);
  }
  HoldFileSizeSignal(const HoldFileSizeSignal&) = delete;
  HoldFileSizeSignal& operator=(const HoldFileSizeSignal&) = delete;
  ~HoldFileSizeSignal() {
    sigset_t pending;
    if (!was_pending_ && ::sigpending(&pending) == 0 && sigismember(&pending, SIGXFSZ) == 1) {
      const struct ::timespec no_wait {};
      (void)::sigtimedwait(&file_size_, nullptr, &no_wait);
    }
    ::pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }

private:
  sigset_t file_size_;
  sigset_t previous_;
  bool was_pending_ = false;
};

inline int write_all(int fd, std::string_view bytes) noexcept {
  const HoldFileSizeSignal hold;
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

/// Which file a name holds itself (its last link not followed).
struct FileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
  bool link = false;
  bool operator==(const FileIdentity& o) const noexcept {
    return device == o.device && inode == o.inode && link == o.link;
  }
  bool operator!=(const FileIdentity& o) const noexcept { return !(*this == o); }
};

inline FileIdentity identity_from(const struct ::stat& status) noexcept {
  return FileIdentity{status.st_dev, status.st_ino, S_ISLNK(status.st_mode)};
}

/// The file `name` names now in the directory open as `dir_fd` (AT_FDCWD: `name` is a path);
/// nullopt when there is none (or it cannot be looked at).
inline std::optional<FileIdentity> identity_at(int dir_fd, const char* name) noexcept {
  struct ::stat status {};
  if (::fstatat(dir_fd, name, &status, AT_SYMLINK_NOFOLLOW) != 0) {
    return std::nullopt;
  }
  return identity_from(status);
}

/// The file `path` names now; nullopt when there is none (or it cannot be looked at).
inline std::optional<FileIdentity> identity_of(const std::filesystem::path& path) noexcept {
  return identity_at(AT_FDCWD, path.c_str());
}

/// The directory `dir` held open (readable, so that it can be fsynced): what is created or
/// renamed through it lands in this directory even if a component of `dir` is later replaced
/// by a symbolic link. -1 with errno set when it cannot be opened.
inline int open_directory(const std::filesystem::path& dir) noexcept {
  return off_standard_streams(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
}

}  // namespace qrecover::io::detail
