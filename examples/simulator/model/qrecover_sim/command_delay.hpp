// Actuation latency: a fixed-capacity ring of the last k commands.
#pragma once

#include <qrecover/action/action_set.hpp>

#include <cstddef>
#include <vector>

namespace qrecover::sim {

/// push() returns the command pushed k calls earlier (stop_command while the ring fills).
/// Storage grows only in set_delay()/reserve(), never per push.
class CommandDelay {
public:
  explicit CommandDelay(std::size_t delay = 0) { set_delay(delay); }

  void reserve(std::size_t capacity) {
    if (capacity > buffer_.size()) {
      buffer_.resize(capacity, stop_command);
    }
  }

  /// Changes k and empties the ring.
  void set_delay(std::size_t delay) {
    reserve(delay);
    delay_ = delay;
    clear();
  }

  /// Refills the ring with stop commands.
  void clear() noexcept {
    for (std::size_t i = 0; i < delay_; ++i) {
      buffer_[i] = stop_command;
    }
    head_ = 0;
  }

  VelocityCommand push(const VelocityCommand& latest) noexcept {
    if (delay_ == 0) {
      return latest;
    }
    const VelocityCommand due = buffer_[head_];
    buffer_[head_] = latest;
    head_ = head_ + 1 == delay_ ? 0 : head_ + 1;
    return due;
  }

  std::size_t delay() const noexcept { return delay_; }

private:
  std::vector<VelocityCommand> buffer_;
  std::size_t delay_ = 0;
  std::size_t head_ = 0;
};

}  // namespace qrecover::sim
