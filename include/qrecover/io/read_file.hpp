// Reading a whole regular file of bounded size; a FIFO, device, directory or socket is refused
// before it is read.
#pragma once

#include "qrecover/io/file_error.hpp"
#include "qrecover/io/posix_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace qrecover::io {

namespace detail {

/// An open regular file and its size. O_NONBLOCK: opening a FIFO must not wait for a writer
/// (it is refused right after, like every file that is not regular).
struct OpenedFile {
  UniqueFd fd;
  std::size_t size = 0;
};

inline OpenedFile open_regular_file(const std::filesystem::path& file, std::size_t max_bytes) {
  // Looked at before it is opened: opening a device can act (rewind a tape, hang up a line).
  struct ::stat named {};
  if (::stat(file.c_str(), &named) != 0) {
    throw FileError(file, 0, fmt::format("cannot open: {}", errno_text(errno)));
  }
  if (!S_ISREG(named.st_mode)) {
    throw FileError(file, 0, fmt::format("is {}, not a regular file", kind_of(named.st_mode)));
  }
  OpenedFile opened;
  opened.fd.reset(
      off_standard_streams(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK)));
  if (opened.fd.get() < 0) {
    throw FileError(file, 0, fmt::format("cannot open: {}", errno_text(errno)));
  }
  struct ::stat status {};
  if (::fstat(opened.fd.get(), &status) != 0) {
    throw FileError(file, 0, fmt::format("cannot stat: {}", errno_text(errno)));
  }
  if (!same_inode(named, status)) {
    throw FileError(file, 0, "was replaced while it was being opened");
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
      throw FileError(file, 0,
                      limit == 0 ? std::string("says it is empty but holds bytes: not a file on "
                                               "disk (a /proc or /sys file?)")
                                 : fmt::format("holds more than {} bytes", limit));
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

}  // namespace qrecover::io
