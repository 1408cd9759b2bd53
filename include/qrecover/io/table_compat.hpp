// Whether a table read from a file means the same as the running configuration's table: the
// one place that compares counts, bin edges, actions and config names.
#pragma once

#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/version.hpp"

#include <fmt/format.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace qrecover::io {

namespace detail {
inline std::string show_action(const VelocityCommand& c) {
  return fmt::format("({} m/s, {} rad/s)", c.linear, c.angular);
}
}  // namespace detail

/// Every difference between a file's meta and the running configuration that makes the
/// table mean something else: state and action counts, bin edges, actions, config name.
/// Empty when compatible. Hyperparameters are not compared (see compatibility_notes).
inline std::vector<std::string> incompatibilities(const TableMeta& in_file,
                                                  const TableMeta& running) {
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
  if (in_file.actions.size() == running.actions.size()) {
    for (std::size_t i = 0; i < in_file.actions.size(); ++i) {
      if (in_file.actions[i] != running.actions[i]) {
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

/// Throws TableFileError naming `file` and every difference unless the table in the file
/// means the same as the running configuration's (see incompatibilities()).
inline void require_compatible(const TableMeta& in_file, const TableMeta& running,
                               const std::filesystem::path& file) {
  const std::vector<std::string> problems = incompatibilities(in_file, running);
  if (!problems.empty()) {
    std::string cause = "the table does not fit the running configuration: ";
    for (std::size_t i = 0; i < problems.size(); ++i) {
      cause += (i == 0 ? "" : "; ") + problems[i];
    }
    detail::fail(file, 0, std::move(cause));
  }
}

}  // namespace qrecover::io
