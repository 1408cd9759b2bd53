// The life of a learner's table file, owned in one place for every program that trains into one
// (qrecover-sim train, the ROS learner node): open (the one-writer lock, the temporaries of killed
// saves removed), start (the file loaded into the trainer, or a fresh table with the old file kept
// as FILE.bak), save after every episode. What happened comes back as data: each program words
// it its own way.
//
//   auto store = qrecover::io::LearnerStore::open("magni.qtable", config);  // throws if locked
//   for (const auto& stale : store.removed_temporaries()) { ... }
//   const qrecover::io::StoreStart start = store.start(trainer);  // start.backup, start.restored
//   ... after every episode, training or evaluation: store.save(trainer);
//   // the lock is released when `store` is destroyed
#pragma once

#include "qrecover/config/learner_config.hpp"
#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/learner_file.hpp"
#include "qrecover/io/table_lock.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace qrecover::io {

/// What the run does with its table file.
enum class StoreUse {
  train,     ///< locked for the store's life; saved after every episode
  evaluate,  ///< no lock, save() writes nothing: the file stays byte for byte (force_new
             ///< still keeps a backup, then evaluates a fresh table)
};

struct StoreOptions {
  StoreUse use = StoreUse::train;
  /// Keep an existing file as FILE.bak (FILE.bak.N) and start with a fresh table.
  bool force_new = false;
  /// A table learnt at another speed: refused, or used at the running one (saved at it).
  OtherSpeed other_speed = OtherSpeed::refuse;
};

/// What LearnerStore::start did. Neither set: there was no file, the table starts fresh.
struct StoreStart {
  std::optional<std::filesystem::path> backup;  ///< force_new: where the old file was kept
  std::optional<RestoredLearner> restored;      ///< the file's learner, now in the trainer
};

class LearnerStore {
public:
  /// Opens `file` (which need not exist) for a learner built from `config`. For training, takes
  /// the table's lock for the store's life and removes the temporaries of killed saves (see
  /// TableLock: throws TableLockedError when another trainer holds it).
  static LearnerStore open(std::filesystem::path file, LearnerConfig config,
                           StoreOptions options = {}) {
    std::optional<TableLock> lock;
    std::optional<SaveTarget> target;
    if (options.use == StoreUse::train) {
      lock.emplace(TableLock::acquire(file));
      // Under the lock, in its folder: the file saved is the file locked and then loaded.
      target.emplace(file, lock->target(), lock->directory_fd(),
                     "the table trained since the last save is not saved");
    }
    return LearnerStore(std::move(file), std::move(config), options, std::move(lock),
                        std::move(target));
  }

  /// The stale temporary files open() removed (none when evaluating).
  const std::vector<std::filesystem::path>& removed_temporaries() const noexcept {
    static const std::vector<std::filesystem::path> none;
    return lock_ ? lock_->removed_temporaries() : none;
  }

  /// Once, before the first episode: with force_new, keeps the file as a backup and leaves the
  /// trainer fresh; otherwise restores the file into `trainer` when it exists (load_learner:
  /// throws naming the file and every difference, the file untouched).
  template <class TrainerT>
  StoreStart start(TrainerT& trainer) {
    if (started_) {
      throw FileError(file_, 0, "LearnerStore::start called twice: the table is already started");
    }
    StoreStart result;
    try {
      if (options_.force_new) {
        result.backup = backup_existing_table(file_);
      } else {
        result.restored = load_learner(file_, config_, trainer, options_.other_speed);
      }
      if (target_) {
        target_->require_unchanged();  // what was loaded is what the name held when locked
      }
    } catch (const std::bad_alloc&) {  // not a bare bad_alloc: the file it was about
      throw FileError(file_, 0,
                      options_.force_new ? "out of memory while keeping it as a backup"
                                         : "out of memory while loading it");
    }
    started_ = true;
    return result;
  }

  /// Call after every episode, training or evaluation alike: an evaluation changes what the
  /// file holds too (the learned trim adapts in it, and a failed one can put the best table
  /// back, ConvergenceParams::restore_best). Saves atomically (save_learner); writes nothing
  /// when evaluating. Refused before start(): it would replace the file with an untrained table.
  template <class TrainerT>
  void save(const TrainerT& trainer) const {
    if (!started_) {
      throw FileError(file_, 0,
                      "LearnerStore::save called before start(): refusing to replace the file "
                      "with a table that was never loaded");
    }
    if (options_.use == StoreUse::train) {
      lock_->require_held();
      target_->require_unchanged();
      require_same_path();
      save_learner(*target_, config_, trainer);
    }
  }

  const std::filesystem::path& file() const noexcept { return file_; }
  const StoreOptions& options() const noexcept { return options_; }

private:
  LearnerStore(std::filesystem::path file, LearnerConfig config, StoreOptions options,
               std::optional<TableLock> lock, std::optional<SaveTarget> target)
      : file_(std::move(file)),
        config_(std::move(config)),
        options_(options),
        lock_(std::move(lock)),
        target_(std::move(target)) {}

  /// The saves go to the file locked and loaded whatever the path now says (SaveTarget), but a
  /// link the user named that now leads elsewhere means the user expects the table there:
  /// refused rather than saved where the user no longer looks.
  void require_same_path() const {
    const std::filesystem::path now = detail::resolve_link(file_);
    if (now != target_->target()) {
      throw FileError(file_, 0,
                      fmt::format("now leads to '{}', not '{}', since this program loaded or last "
                                  "saved it: refusing to save; the table trained since the last "
                                  "save is not saved",
                                  now.string(), target_->target().string()));
    }
  }

  std::filesystem::path file_;
  LearnerConfig config_;
  StoreOptions options_;
  std::optional<TableLock> lock_;
  mutable std::optional<SaveTarget> target_;  ///< training only: where every save goes
  bool started_ = false;
};

}  // namespace qrecover::io
