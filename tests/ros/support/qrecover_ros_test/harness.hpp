// What every ROS integration test needs: a private rosmaster on a free loopback port, child
// processes that are always stopped by PID (and die with the test if it is killed), and
// bounded waits. Run the test inside `run_in_netns.sh` (a private network namespace).
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace qrecover_ros_test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Polls `done` every 10 ms until it holds or `timeout_s` passes; returns whether it held.
inline bool wait_until(const std::function<bool()>& done, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (done()) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// A free TCP port on 127.0.0.1.
inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) {
    throw std::runtime_error("socket() failed");
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("could not bind a loopback port");
  }
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

inline bool port_accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) {
    return false;
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  ::close(fd);
  return ok;
}

/// A child process, stopped by PID when this object goes (SIGTERM, then SIGKILL).
class Process {
public:
  Process() = default;
  /// Starts argv[0] (searched on PATH) with stdout and stderr to `log`.
  Process(std::vector<std::string> argv, const fs::path& log) : name_(argv.at(0)), log_(log) {
    std::vector<char*> args;
    for (std::string& a : argv) {
      args.push_back(a.data());
    }
    args.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) {
      throw std::runtime_error("fork failed for " + name_);
    }
    if (pid_ == 0) {
      // Die with the test, even if the test is killed before it can clean up.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) {
        ::_exit(127);
      }
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
        ::close(fd);
      }
      ::execvp(args[0], args.data());
      std::perror("execvp");
      ::_exit(127);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  Process(Process&& other) noexcept { *this = std::move(other); }
  Process& operator=(Process&& other) noexcept {
    if (this != &other) {
      stop();
      pid_ = std::exchange(other.pid_, -1);
      status_ = other.status_;
      name_ = std::move(other.name_);
      log_ = std::move(other.log_);
    }
    return *this;
  }
  ~Process() { stop(); }

  pid_t pid() const noexcept { return pid_; }
  const fs::path& log() const noexcept { return log_; }

  void signal(int sig) const {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, sig);
    }
  }

  /// Exit status once it has exited (within `timeout_s`), else nullopt. A process killed by a
  /// signal gives 128 + the signal number.
  std::optional<int> wait_exit(double timeout_s) {
    if (pid_ <= 0) {
      return status_;
    }
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      if (reap()) {
        return status_;
      }
      if (Clock::now() >= end) {
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  bool running() { return pid_ > 0 && !reap(); }

  /// SIGTERM, up to 5 s, then SIGKILL.
  void stop() {
    if (pid_ <= 0 || status_) {
      return;
    }
    ::kill(pid_, SIGTERM);
    if (!wait_exit(5.0)) {
      ::kill(pid_, SIGKILL);
      wait_exit(5.0);
    }
  }

  std::string log_text() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

private:
  bool reap() {
    if (status_) {
      return true;
    }
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return true;
    }
    return false;
  }

  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string name_;
  fs::path log_;
};

/// A temporary folder for ROS_HOME, ROS_LOG_DIR, logs and files; kept when KEEP_ROS_TEST_DIR is
/// set (for debugging), removed otherwise.
class TempDir {
public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "qrecover-ros-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    if (std::getenv("KEEP_ROS_TEST_DIR") == nullptr) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    } else {
      std::fprintf(stderr, "kept %s\n", path_.c_str());
    }
  }
  const fs::path& path() const noexcept { return path_; }

private:
  fs::path path_;
};

/// A rosmaster of our own; sets this process's ROS environment (inherited by children).
class RosMaster {
public:
  explicit RosMaster(const TempDir& dir) : port_(free_port()) {
    const fs::path home = dir.path() / "ros_home";
    fs::create_directories(home / "log");
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", home.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (home / "log").c_str(), 1);
    master_ =
        Process({"rosmaster", "--core", "-p", std::to_string(port_)}, dir.path() / "rosmaster.log");
    if (!wait_until([&] { return port_accepts(port_); }, 15.0)) {
      throw std::runtime_error("rosmaster did not start on port " + std::to_string(port_) + ": " +
                               master_.log_text());
    }
  }
  const std::string& uri() const noexcept { return uri_; }
  Process& process() noexcept { return master_; }

private:
  int port_;
  std::string uri_;
  Process master_;
};

}  // namespace qrecover_ros_test
