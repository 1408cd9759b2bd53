// What every node's main() does around its work: roscpp without its SIGINT handler and without
// its shutdown on the master's request (the node stops the robot itself, while roscpp can still
// send the zero), and an exception reported as exit status 2.
#pragma once

#include <ros/ros.h>
#include <ros/xmlrpc_manager.h>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <string>

namespace qrecover::magni {

namespace detail {
inline void (*g_stop_handler)(int) = nullptr;
inline std::atomic<bool> g_master_shutdown{false};
inline std::mutex g_master_reason_mutex;
inline std::string g_master_reason;

/// The master's "shutdown" call (another node took this name, or `rosnode kill`): a stop
/// request like SIGTERM. roscpp's own handler would end roscpp at once, and the node's zero
/// velocity with it: the base kept the last command.
inline void on_master_shutdown(XmlRpc::XmlRpcValue& params, XmlRpc::XmlRpcValue& result) {
  {
    const std::lock_guard<std::mutex> lock(g_master_reason_mutex);
    if (params.getType() == XmlRpc::XmlRpcValue::TypeArray && params.size() > 1 &&
        params[1].getType() == XmlRpc::XmlRpcValue::TypeString) {
      g_master_reason = static_cast<std::string>(params[1]);
    }
  }
  g_master_shutdown = true;
  if (g_stop_handler != nullptr) {
    g_stop_handler(SIGTERM);
  }
  result = ros::xmlrpc::responseInt(1, "", 0);
}
}  // namespace detail

/// ros::init as `name`, with `on_signal` for SIGINT, SIGTERM and the master's shutdown request.
/// Standard output is line buffered: a log file (a script's redirection) gets each line as it
/// is written, not at exit.
inline void init_node(int& argc, char** argv, const char* name, void (*on_signal)(int)) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, name, ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  detail::g_stop_handler = on_signal;
  ros::start();  // binds roscpp's "shutdown", replaced here
  ros::XMLRPCManager::instance()->unbind("shutdown");
  ros::XMLRPCManager::instance()->bind("shutdown", detail::on_master_shutdown);
}

/// Why the master asked this node to shut down, if it did ("new node registered with same
/// name" when another node started under this name).
inline std::optional<std::string> master_shutdown_reason() {
  if (!detail::g_master_shutdown) {
    return std::nullopt;
  }
  const std::lock_guard<std::mutex> lock(detail::g_master_reason_mutex);
  return detail::g_master_reason;
}

/// Under roslaunch, a node that finished its work ends the launch as Ctrl-C would: roslaunch then
/// stops every node in order, instead of announcing a "REQUIRED process has died" when the
/// required node exits normally. Returns once roslaunch has asked this node to stop
/// (`stopped()`) or after 5 s.
inline void end_parent_launch(bool (*stopped)()) {
  const pid_t parent = ::getppid();
  std::ifstream cmdline("/proc/" + std::to_string(parent) + "/cmdline");
  const std::string text((std::istreambuf_iterator<char>(cmdline)),
                         std::istreambuf_iterator<char>());
  if (text.find("roslaunch") == std::string::npos || ::kill(parent, SIGINT) != 0) {
    return;  // not started by roslaunch (rosrun, a test, a launch-prefix wrapper)
  }
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(5.0);
  while (!stopped() && ros::WallTime::now() < end) {
    ros::WallDuration(0.02).sleep();
  }
}

/// Status of `body()`, or 2 when it throws: the error goes to rosconsole and to stderr (which
/// outlives rosconsole, and is what a user starting the node by hand reads).
template <class Body>
int run_reporting_errors(const char* name, Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", name, e.what());
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  }
}

}  // namespace qrecover::magni
