// What every node's main() does around its work: roscpp without its SIGINT handler (the node
// stops the robot itself on a signal), and an exception reported as exit status 2.
#pragma once

#include <ros/ros.h>

#include <csignal>
#include <cstdio>
#include <exception>

namespace qrecover::magni {

/// ros::init as `name`, with `on_signal` for SIGINT and SIGTERM.
inline void init_node(int& argc, char** argv, const char* name, void (*on_signal)(int)) {
  ros::init(argc, argv, name, ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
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
