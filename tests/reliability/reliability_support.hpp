// Shared helpers of the reliability tests: scratch directories and small example tables.
#pragma once

#include "qrecover/io.hpp"
#include "qrecover/qrecover.hpp"

#include <fmt/format.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>

namespace qrecover::testing {

/// A fresh directory under the system temp dir, removed with everything in it at scope exit.
class ScratchDir {
public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "qrecover-rel-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path_ = pattern;
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ignored);
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const noexcept { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open " + file.string());
  }
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void spit(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("cannot write " + file.string());
  }
}

/// Number of entries in a directory (to see that no temporary file was left behind).
inline std::size_t entry_count(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++n;
  }
  return n;
}

/// What a forked child reported: its exit status (as from waitpid) and the text it sent back.
struct ChildResult {
  int status = 0;
  std::string message;
  bool exited_with(int code) const { return WIFEXITED(status) && WEXITSTATUS(status) == code; }
};

/// Runs `body(message)` in a forked child that exits with body's return value (99 on an
/// exception); `message` travels back through a pipe. The child never returns into Catch.
template <class Body>
ChildResult run_in_child(Body&& body) {
  int fds[2];
  if (::pipe(fds) != 0) {
    throw std::runtime_error("pipe failed");
  }
  const ::pid_t pid = ::fork();
  if (pid < 0) {
    throw std::runtime_error("fork failed");
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::string message;
    int code = 99;
    try {
      code = body(message);
    } catch (const std::exception& e) {
      message = std::string("unexpected exception: ") + e.what();
    } catch (...) {
      message = "unexpected exception";
    }
    const char* data = message.data();
    std::size_t left = message.size();
    while (left > 0) {
      const ::ssize_t n = ::write(fds[1], data, left);
      if (n <= 0) {
        break;
      }
      data += n;
      left -= static_cast<std::size_t>(n);
    }
    ::_exit(code);
  }
  ::close(fds[1]);
  ChildResult result;
  char buffer[4096];
  for (;;) {
    const ::ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      break;
    }
    result.message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  while (::waitpid(pid, &result.status, 0) < 0 && errno == EINTR) {
  }
  return result;
}

/// The meta of a table with `angle_bins` angle bins crossed with `actions` previous actions.
inline io::TableMeta example_meta(std::size_t angle_bins, std::size_t actions) {
  io::TableMeta meta;
  meta.config_name = "optimized";
  for (std::size_t i = 1; i < angle_bins; ++i) {
    meta.bin_edges_rad.push_back(-0.3 +
                                 0.6 * static_cast<double>(i) / static_cast<double>(angle_bins));
  }
  meta.state_count = angle_bins * actions;
  meta.action_count = actions;
  for (std::size_t a = 0; a < actions; ++a) {
    meta.actions.push_back(VelocityCommand{
        0.2, deg_to_rad(-50.0 + 100.0 * static_cast<double>(a) /
                                    static_cast<double>(actions > 1 ? actions - 1 : 1))});
  }
  meta.hyperparameters = {{"gamma", "0.5"}, {"explorer", "least-visited"}, {"seed", "42"}};
  meta.training_episodes = 120;
  return meta;
}

/// A table whose every entry differs: Q(s, a) = s - a / 8 and visits s * 100 + a.
template <class Table>
void fill_example(Table& table) {
  for (std::size_t s = 0; s < table.states(); ++s) {
    for (std::size_t a = 0; a < table.actions(); ++a) {
      table.set_value(s, a, static_cast<double>(s) - static_cast<double>(a) / 8.0);
      table.set_visits(s, a, s * 100 + a);
    }
  }
}

/// A valid file: 2 angle bins x 3 previous actions = 6 states, 3 actions.
inline std::string example_table_text() {
  io::DynamicTable table(6, 3);
  fill_example(table);
  return io::format_table(example_meta(2, 3), table);
}

/// `text` with its checksum line recomputed, as a hand edit that follows the docs does: only
/// the change under test is wrong.
inline std::string reseal(const std::string& text) {
  const std::string body = text.substr(0, text.rfind("crc32: "));
  return body + fmt::format("crc32: {:08x}\n", io::crc32(body));
}

}  // namespace qrecover::testing
