#include "commands.hpp"

#include "qrecover_examples/trajectory_csv.hpp"

#include "qrecover/error.hpp"
#include "qrecover/io/atomic_file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cstdio>
#include <iostream>
#include <new>
#include <string>

namespace qrecover::sim::cli {

int run_experiment_command(const ExperimentOptions& options, const ExperimentFlags& flags) {
  ProgressFn progress;
  if (::isatty(STDERR_FILENO) == 1) {
    progress = [](std::size_t done, std::size_t total) {
      fmt::print(stderr, "\r{} of {} runs ({:.0f} %)   ", done, total,
                 100.0 * static_cast<double>(done) / static_cast<double>(total));
      std::fflush(stderr);
    };
  }
  const ExperimentResult result = run_experiment(options, progress);
  if (progress) {
    fmt::print(stderr, "\r{:40}\r", "");
    std::fflush(stderr);
  }
  // The JSON is built only when asked for: with many evaluations it is the largest thing.
  try {
    if (flags.json || !flags.json_file.empty()) {
      const std::string text = to_json(options, result).dump(2) + "\n";
      if (!flags.json_file.empty()) {
        io::write_output_file(flags.json_file, text);
      }
      if (flags.json) {
        std::cout << text;
      }
    }
    if (!flags.json) {
      print_table(std::cout, options, result);
    }
    if (!flags.pi_trajectory_csv.empty() && result.pi) {
      std::string csv(trajectory_csv_header);
      append_trajectory_rows(csv, 0, "pi", result.pi->first_steps, options.scenario.period_s);
      io::write_output_file(flags.pi_trajectory_csv, csv);
    }
  } catch (const std::bad_alloc&) {
    throw Error(
        fmt::format("out of memory while summarising the results of --seeds {}", options.seeds));
  }
  std::cout.flush();
  return std::cout.good() ? 0 : 1;
}

}  // namespace qrecover::sim::cli
