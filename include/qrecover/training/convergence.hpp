// What a trainer keeps of its greedy evaluations (ConvergenceParams): the run of passes that
// lets training act greedily, and the best evaluated table to go back to. The run of passes is
// the one count of passing evaluations in a row; run_session's stop rule reads it too.
#pragma once

#include "qrecover/training/episode_record.hpp"
#include "qrecover/training/trainer_params.hpp"

#include <cstddef>
#include <optional>

namespace qrecover {

template <class Table>
class Convergence {
public:
  explicit Convergence(const ConvergenceParams& params) : params_(params) {}

  /// Passing evaluations in a row, ending with the last one followed.
  std::size_t passes_in_a_row() const noexcept { return passes_in_a_row_; }

  /// True while training episodes explore (see ConvergenceParams::greedy_after_passes).
  bool exploring() const noexcept {
    return params_.greedy_after_passes == 0 || passes_in_a_row_ < params_.greedy_after_passes;
  }

  /// After an evaluation of `table`: a pass extends the run and may keep the table as the
  /// best; a failure ends the run and goes back to the best table, once.
  void follow(const EpisodeSummary& evaluation, Table& table) {
    if (evaluation.passed) {
      ++passes_in_a_row_;
      const double rms = evaluation_rms_m(evaluation);
      if (params_.restore_best && (!best_ || rms < best_rms_m_)) {
        if (best_) {
          *best_ = table;
        } else {
          best_.emplace(table);
        }
        best_rms_m_ = rms;
      }
      return;
    }
    passes_in_a_row_ = 0;
    if (best_) {
      table = *best_;
      best_.reset();
    }
  }

  /// Forgets the run and the best table (learning re-opened for a changed damage).
  void reset() noexcept {
    passes_in_a_row_ = 0;
    best_.reset();
  }

private:
  ConvergenceParams params_;
  std::size_t passes_in_a_row_ = 0;
  std::optional<Table> best_;  ///< ConvergenceParams::restore_best
  double best_rms_m_ = 0.0;
};

}  // namespace qrecover
