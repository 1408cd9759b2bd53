#include "commands.hpp"

#include "qrecover/io/atomic_file.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cstdio>
#include <iostream>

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
  const nlohmann::json j = to_json(options, result);
  if (!flags.json_file.empty()) {
    io::write_output_file(flags.json_file, j.dump(2) + "\n");
  }
  if (flags.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    print_table(std::cout, options, result);
  }
  std::cout.flush();
  return std::cout.good() ? 0 : 1;
}

}  // namespace qrecover::sim::cli
