// Command-line flags shared by the subcommands: the scenario (damage and robot) and the
// learner hyperparameters. Every bad value is reported by CLI11 naming the flag.
#pragma once

#include "qrecover_sim/scenario.hpp"

#include "qrecover/config/learner_config.hpp"
#include "qrecover_sim/pi_baseline.hpp"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace qrecover::sim::cli {

/// What a trajectory CSV may grow to in memory before it is written at the end of training.
inline constexpr std::uint64_t max_trajectory_csv_bytes = std::uint64_t{1} << 30;

/// Damage and robot flags, one per field of the table in qrecover_sim/scenario.hpp, written
/// straight into a Scenario; plus --change-at-episode.
class ScenarioFlags {
public:
  void add_to(CLI::App& app);
  /// Cross-flag checks and derived fields after parsing; throws CLI::ValidationError naming
  /// the flag.
  void check();
  const Scenario& scenario() const noexcept { return scenario_; }

private:
  Scenario scenario_;
  std::map<std::string, CLI::Option*> options_;  ///< by flag
  std::size_t change_at_ = 0;
  CLI::Option* change_at_opt_ = nullptr;

  /// --route and --laps; check_route loads the route (refusing it naming the flag) and makes
  /// an episode its length, judged over a lap.
  void add_route_flags(CLI::App& app);
  void check_route();
  CLI::Option* route_opt_ = nullptr;
  CLI::Option* laps_opt_ = nullptr;
};

/// Learner hyperparameter overrides, applied on top of each named configuration: one flag per
/// field of the table in qrecover/config/learner_fields.hpp, plus --no-recovery.
class LearnerFlags {
public:
  void add_to(CLI::App& app);
  /// The named configuration with every given flag applied and speed set from the scenario.
  LearnerConfig apply(LearnerConfig base, const Scenario& scenario) const;
  /// Reads the comma lists and the kind names and makes the cross-flag checks; throws
  /// CLI::ValidationError naming the flag.
  void check();

private:
  /// One field's flag. Numbers, counts and true/false are read by CLI11 straight into the
  /// field of values_; kind names and comma lists into `text`, read by check().
  struct Given {
    CLI::Option* option = nullptr;
    std::string text;
  };
  bool given(const char* flag) const { return given_.at(flag).option->count() > 0; }

  LearnerConfig values_;                ///< the given flags' values, field by field
  std::map<std::string, Given> given_;  ///< by flag (a map: CLI11 keeps references to `text`)
  CLI::Option* no_recovery_opt_ = nullptr;
};

/// PI baseline gains.
class PiFlags {
public:
  void add_to(CLI::App& app);
  const PiGains& gains() const noexcept { return gains_; }

private:
  PiGains gains_{};
};

/// The named configuration; throws CLI::ValidationError("--config", ...) listing the names.
LearnerConfig named_learner_or_throw(const std::string& name);

/// Throws CLI::ValidationError naming `flag` unless `file` can be an output (checked before
/// hours of training, not after): not empty, not a folder, in a folder that exists, a regular
/// file or a new name (io::output_target; with `streams` also /dev/null and this program's
/// standard output or error), and its folder takes a test file of `probe_bytes` (an
/// unwritable folder, a full disk, an over-long name: io::probe_output).
void require_output_file(const std::string& file, const char* flag, bool streams,
                         std::size_t probe_bytes);

/// Bytes to probe an output's folder with when its size is not known before the end.
inline constexpr std::size_t output_probe_bytes = std::size_t{64} << 10;

/// A file given to a flag; `file` empty means the flag was not given.
struct NamedFile {
  const char* flag;
  std::string file;
};

/// Throws CLI::ValidationError naming both flags when two of `files` are one file (the same
/// path, a hard link, a symbolic link): one output would destroy the other.
void require_distinct_files(const std::vector<NamedFile>& files);

/// A finite number in a range, in decimal (a subnormal like 1e-320 is a number; hex, inf and
/// nan are not); `lo_open`/`hi_open` exclude the bound.
CLI::Validator number_in(double lo, double hi, bool lo_open = false, bool hi_open = false);

/// true or false, in the words users expect (true/false, on/off, yes/no, 1/0, any case); CLI11
/// alone would take any number ('2', '0x1', '1e0', '-5') for one or the other.
CLI::Validator boolean_word();

/// A whole number in [lo, hi] in plain decimal: digits only, no sign, no leading zero, not
/// empty. CLI11 alone would read '-1' as 2^64 - 1, '0x10' as 16 and '010' as 8.
CLI::Validator count_in(std::uint64_t lo, std::uint64_t hi);

}  // namespace qrecover::sim::cli
