// Topics a test watches on their own queue and thread, beside the nodes under test (or the IO
// under test, which spins the global queue). Include only from C++17 test files.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/spinner.h>

#include <cstdint>
#include <memory>
#include <string>

namespace qrecover_ros_test {

class Listener {
public:
  Listener() = default;
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  ~Listener() { stop(); }

  /// `owner->*cb` gets every message on `topic`, on this listener's thread.
  template <class M, class Owner>
  ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, Owner* owner,
                            void (Owner::*cb)(const typename M::ConstPtr&),
                            std::uint32_t depth = 1000) {
    ros::SubscribeOptions o = ros::SubscribeOptions::create<M>(
        topic, depth, boost::bind(cb, owner, boost::placeholders::_1), ros::VoidPtr(), &queue_);
    return nh.subscribe(o);
  }
  /// Runs the callbacks from now on.
  void start() {
    spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
    spinner_->start();
  }
  /// No callback runs after this returns: an owner calls it first in its destructor, before the
  /// members its callbacks touch are gone.
  void stop() {
    if (spinner_) {
      spinner_->stop();
    }
  }

private:
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

}  // namespace qrecover_ros_test
