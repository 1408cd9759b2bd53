// Whether a table read from a file means the same as the running configuration's table: the
// one place that compares counts, bin edges, actions and config names.
#pragma once

#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace qrecover::io {

namespace detail {
inline std::string show_action(const VelocityCommand& c) {
  return fmt::format("({} m/s, {} rad/s)", c.linear, c.angular);
}
}  // namespace detail

/// The one linear speed every action of `meta` drives at; nullopt with no actions or several.
inline std::optional<double> table_speed(const TableMeta& meta) {
  for (const VelocityCommand& a : meta.actions) {
    if (a.linear != meta.actions.front().linear) {
      return std::nullopt;
    }
  }
  return meta.actions.empty() ? std::nullopt : std::optional<double>(meta.actions.front().linear);
}

/// A table learnt at one speed, run at another (both from table_speed).
struct SpeedChange {
  double in_file_m_s = 0.0;
  double running_m_s = 0.0;
};

/// The speeds when the file's table and the running configuration each drive at one speed and
/// these differ: a whole-table difference, told apart so that a program can say which of its
/// settings to change.
inline std::optional<SpeedChange> speed_change(const TableMeta& in_file, const TableMeta& running) {
  const std::optional<double> from = table_speed(in_file);
  const std::optional<double> to = table_speed(running);
  if (!from || !to || *from == *to) {
    return std::nullopt;
  }
  return SpeedChange{*from, *to};
}

/// What loading does with a table learnt at another speed than the running one.
enum class OtherSpeed {
  refuse,  ///< a difference: the table's states meant other motions
  use      ///< its turn rates at the running speed (a speed transfer; docs/routes.md measures it)
};

/// require_compatible's refusal; speed_change() is set when the speed is one of the differences.
class TableMismatchError : public TableFileError {
public:
  TableMismatchError(std::filesystem::path file, std::string cause,
                     std::optional<SpeedChange> speed)
      : TableFileError(std::move(file), 0, std::move(cause)), speed_(speed) {}
  const std::optional<SpeedChange>& speed_change() const noexcept { return speed_; }

private:
  std::optional<SpeedChange> speed_;
};

/// Every difference between a file's meta and the running configuration that makes the
/// table mean something else: state and action counts, bin edges, actions (with
/// OtherSpeed::use, their turn rates only), config name. Empty when compatible. Hyperparameters
/// are not compared (see compatibility_notes).
inline std::vector<std::string> incompatibilities(const TableMeta& in_file,
                                                  const TableMeta& running,
                                                  OtherSpeed other_speed = OtherSpeed::refuse) {
  std::vector<std::string> out;
  if (in_file.config_name != running.config_name) {
    out.push_back(fmt::format("the file was trained with config '{}', the running config is '{}'",
                              in_file.config_name, running.config_name));
  }
  if (in_file.state_count != running.state_count) {
    out.push_back(fmt::format("the file has {} states, the running config {}", in_file.state_count,
                              running.state_count));
  }
  if (in_file.action_count != running.action_count) {
    out.push_back(fmt::format("the file has {} actions, the running config {}",
                              in_file.action_count, running.action_count));
  }
  if (in_file.bin_edges_rad.size() != running.bin_edges_rad.size()) {
    out.push_back(fmt::format("the file has {} bin edges, the running config {}",
                              in_file.bin_edges_rad.size(), running.bin_edges_rad.size()));
  } else {
    for (std::size_t i = 0; i < in_file.bin_edges_rad.size(); ++i) {
      if (in_file.bin_edges_rad[i] != running.bin_edges_rad[i]) {
        // In degrees too, the unit configurations are written in.
        out.push_back(fmt::format(
            "bin edge {} is {} rad ({:.6g} deg) in the file, {} rad ({:.6g} deg) in the running "
            "config",
            i, in_file.bin_edges_rad[i], rad_to_deg(in_file.bin_edges_rad[i]),
            running.bin_edges_rad[i], rad_to_deg(running.bin_edges_rad[i])));
        break;
      }
    }
  }
  const std::optional<SpeedChange> speed = speed_change(in_file, running);
  if (speed && other_speed == OtherSpeed::refuse) {
    out.push_back(fmt::format(
        "the table was learnt at {} m/s, the running config drives at {} m/s (a table holds one "
        "speed: run at the table's speed to go on with it, or learn a new table for the new one)",
        speed->in_file_m_s, speed->running_m_s));
  }
  if (in_file.actions.size() == running.actions.size()) {
    for (std::size_t i = 0; i < in_file.actions.size(); ++i) {
      // With the speed named above, only the turn rates are left to compare.
      if (speed ? in_file.actions[i].angular != running.actions[i].angular
                : in_file.actions[i] != running.actions[i]) {
        out.push_back(fmt::format("action {} is {} in the file, {} in the running config", i,
                                  detail::show_action(in_file.actions[i]),
                                  detail::show_action(running.actions[i])));
        break;
      }
    }
  } else if (in_file.action_count == running.action_count) {
    out.push_back(fmt::format("the file lists {} actions, the running config {}",
                              in_file.actions.size(), running.actions.size()));
  }
  return out;
}

/// Differences worth a warning that do not change what the table means: hyperparameters
/// (a continued run may tune them) and the library version that wrote the file.
inline std::vector<std::string> compatibility_notes(const TableMeta& in_file,
                                                    const TableMeta& running) {
  std::vector<std::string> out;
  for (const auto& [name, value] : in_file.hyperparameters) {
    bool found = false;
    for (const auto& [running_name, running_value] : running.hyperparameters) {
      if (running_name == name) {
        found = true;
        if (running_value != value) {
          out.push_back(fmt::format("hyperparameter {} was {} in the file, is {} now", name, value,
                                    running_value));
        }
      }
    }
    if (!found) {
      out.push_back(fmt::format("hyperparameter {} = {} in the file is not set now", name, value));
    }
  }
  for (const auto& [name, value] : running.hyperparameters) {
    bool found = false;
    for (const auto& entry : in_file.hyperparameters) {
      found = found || entry.first == name;
    }
    if (!found) {
      out.push_back(fmt::format("hyperparameter {} = {} is new (not in the file)", name, value));
    }
  }
  if (!in_file.library_version.empty() && in_file.library_version != version_string) {
    out.push_back(fmt::format("the file was written by qrecover {}, this is {}",
                              in_file.library_version, version_string));
  }
  return out;
}

/// Throws TableMismatchError naming `file` and every difference unless the table in the file
/// means the same as the running configuration's (see incompatibilities()).
inline void require_compatible(const TableMeta& in_file, const TableMeta& running,
                               const std::filesystem::path& file,
                               OtherSpeed other_speed = OtherSpeed::refuse) {
  const std::vector<std::string> problems = incompatibilities(in_file, running, other_speed);
  if (!problems.empty()) {
    std::string cause = "the table does not fit the running configuration: ";
    for (std::size_t i = 0; i < problems.size(); ++i) {
      cause += (i == 0 ? "" : "; ") + problems[i];
    }
    throw TableMismatchError(file, std::move(cause), speed_change(in_file, running));
  }
}

}  // namespace qrecover::io
