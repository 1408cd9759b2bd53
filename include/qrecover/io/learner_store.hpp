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
    if (options.use == StoreUse::train) {
      lock.emplace(TableLock::acquire(file));
    }
    return LearnerStore(std::move(file), std::move(config), options, std::move(lock));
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
        result.restored = load_learner(file_, config_, trainer);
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
      require_same_file();
      save_learner(file_, config_, trainer);
      saved_ = detail::identity_of(target_);
    }
  }

  const std::filesystem::path& file() const noexcept { return file_; }
  const StoreOptions& options() const noexcept { return options_; }

private:
  LearnerStore(std::filesystem::path file, LearnerConfig config, StoreOptions options,
               std::optional<TableLock> lock)
      : file_(std::move(file)),
        target_(detail::resolve_link(file_)),
        config_(std::move(config)),
        options_(options),
        lock_(std::move(lock)),
        saved_(detail::identity_of(target_)) {}

  /// The file saved must be the file locked and loaded: a path swapped since for a symbolic
  /// link (or another file, or none) would make the next save write somewhere else.
  void require_same_file() const {
    const std::filesystem::path now = detail::resolve_link(file_);
    const std::optional<detail::FileIdentity> found = detail::identity_of(target_);
    if (now == target_ && found == saved_) {
      return;
    }
    const std::string what = !found        ? std::string("was removed")
                             : found->link ? fmt::format("was replaced by a symbolic link to '{}'",
                                                         detail::resolve_link(target_).string())
                             : now != target_ ? fmt::format("now leads to '{}', not '{}'",
                                                            now.string(), target_.string())
                             : !saved_        ? std::string("was created by another program")
                                              : std::string("was replaced by another file");
    throw FileError(file_, 0,
                    fmt::format("{} since this program loaded or last saved it: refusing to save "
                                "over it; the table trained since the last save is not saved",
                                what));
  }

  std::filesystem::path file_;
  std::filesystem::path target_;  ///< file_ with its links followed when opened
  LearnerConfig config_;
  StoreOptions options_;
  std::optional<TableLock> lock_;
  mutable std::optional<detail::FileIdentity> saved_;  ///< target_ as loaded or last saved
  bool started_ = false;
};

}  // namespace qrecover::io
