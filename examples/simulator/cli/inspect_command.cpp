#include "commands.hpp"

#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/table_file.hpp"

#include <fmt/format.h>

#include <string>

namespace qrecover::sim::cli {
namespace {

std::string bin_label(const std::vector<double>& edges_rad, std::size_t angle_bin) {
  if (edges_rad.empty()) {
    return "";
  }
  if (angle_bin == 0) {
    return fmt::format("< {:g}", rad_to_deg(edges_rad.front()));
  }
  if (angle_bin >= edges_rad.size()) {
    return fmt::format(">= {:g}", rad_to_deg(edges_rad.back()));
  }
  return fmt::format("[{:g}, {:g})", rad_to_deg(edges_rad[angle_bin - 1]),
                     rad_to_deg(edges_rad[angle_bin]));
}

}  // namespace

int run_inspect(const std::string& file) {
  const io::LoadedTable loaded = io::load_table(file);
  const io::TableMeta& m = loaded.meta;
  const io::DynamicTable& t = loaded.table;
  fmt::print("{}: valid qrecover Q table (written by qrecover {})\n", io::quoted_name(file),
             m.library_version);
  fmt::print("config: {}   training episodes: {}   states: {}   actions: {}   updates: {}\n",
             m.config_name, m.training_episodes, m.state_count, m.action_count, t.total_visits());
  for (const auto& [name, value] : m.hyperparameters) {
    fmt::print("  {} = {}\n", name, value);
  }
  fmt::print("learned trim: {:g} deg/s (trim_rad_s {})\n", rad_to_deg(m.trim_rad_s), m.trim_rad_s);
  if (m.lane_damage) {
    fmt::print("lane's damage: {:g} deg/s, measured at {:g} deg/s, spread {:g} deg/s\n",
               rad_to_deg(m.lane_damage->rate_rad_s), rad_to_deg(m.lane_damage->turn_rad_s),
               rad_to_deg(m.lane_damage->spread_rad_s));
  }
  std::string header = fmt::format("{:<20}", "state (deg)");
  for (const VelocityCommand& a : m.actions) {
    header += fmt::format(" {:>9}", fmt::format("{:g}", rad_to_deg(a.angular)));
  }
  fmt::print(
      "Q values (top) and visit counts (below) per turn rate in deg/s; * = greedy choice (ties "
      "broken at random)\n");
  fmt::print("{}\n", header);
  const std::size_t angle_bins = m.bin_edges_rad.empty() ? 0 : m.bin_edges_rad.size() + 1;
  for (std::size_t s = 0; s < t.states(); ++s) {
    const double best = t.max_value(s);
    std::string q_line = fmt::format(
        "{:<20}", fmt::format("{:2} {}", s,
                              angle_bins > 0 ? bin_label(m.bin_edges_rad, s % angle_bins) : ""));
    std::string n_line = fmt::format("{:<20}", "");
    for (std::size_t a = 0; a < t.actions(); ++a) {
      const double q = t.value(s, a);
      q_line += fmt::format(" {:>8.3f}{}", q, q == best ? '*' : ' ');
      n_line += fmt::format(" {:>8} ", t.visits(s, a));
    }
    fmt::print("{}\n{}\n", q_line, n_line);
  }
  return 0;
}

}  // namespace qrecover::sim::cli
