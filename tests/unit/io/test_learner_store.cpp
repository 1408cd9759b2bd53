// LearnerStore, the one owner of a learner's table file: open locks it and removes stale
// temporaries, start loads it (with notes) or backs it up for force_new, save writes it, and an
// evaluation changes what it holds (so both programs save after every episode).
#include <qrecover/config/presets.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/io/learner_store.hpp>
#include <qrecover/io/table_file.hpp>

#include <catch2/catch.hpp>

#include "reliability/reliability_support.hpp"
#include "reliability/store_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

using Catch::Matchers::Contains;
using qrecover::LearnerConfig;
using qrecover::io::LearnerStore;
using qrecover::io::StoreStart;
using qrecover::io::StoreUse;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;
using qrecover::testing::spit;
namespace fs = std::filesystem;

namespace {

qrecover::TrainerParams params_of(const LearnerConfig& c) {
  return qrecover::trainer_params(c, {}, 11);
}

template <class TrainerT>
void run(TrainerT& trainer, std::size_t episodes,
         qrecover::EpisodeMode mode = qrecover::EpisodeMode::train) {
  qrecover::testing::run_toy_episodes(trainer, episodes, mode);
}

/// Starts a fresh trainer for `c` from `store` and hands both to `body(trainer, start)`.
template <class Body>
void with_started(LearnerStore& store, const LearnerConfig& c, Body&& body) {
  qrecover::with_trainer(c, params_of(c), [&](auto& trainer) {
    const StoreStart start = store.start(trainer);
    body(trainer, start);
    return 0;
  });
}

/// Opens `file` for training, starts a fresh trainer from it, trains `episodes` and saves.
void train_into(const fs::path& file, const LearnerConfig& c, std::size_t episodes) {
  LearnerStore store = LearnerStore::open(file, c);
  with_started(store, c, [&](auto& trainer, const StoreStart&) {
    run(trainer, episodes);
    store.save(trainer);
  });
}

}  // namespace

TEST_CASE("a store on a new file starts fresh, holds the lock and creates the file on save") {
  ScratchDir dir;
  const fs::path file = dir / "new.qtable";
  const LearnerConfig c = qrecover::presets::optimized();
  LearnerStore store = LearnerStore::open(file, c);
  CHECK(store.removed_temporaries().empty());
  CHECK(fs::exists(dir / "new.qtable.lock"));
  with_started(store, c, [&](auto& trainer, const StoreStart& start) {
    CHECK(!start.backup);
    CHECK(!start.restored);
    CHECK(!fs::exists(file));  // nothing is written before the first save
    run(trainer, 2);
    store.save(trainer);
  });
  CHECK(qrecover::io::load_table(file).meta.training_episodes == 2);
}

TEST_CASE("a store restores an existing file into the trainer, with a note per difference") {
  ScratchDir dir;
  const fs::path file = dir / "resume.qtable";
  const LearnerConfig saved = qrecover::presets::optimized();
  train_into(file, saved, 3);
  const qrecover::io::LoadedTable on_disk = qrecover::io::load_table(file);
  LearnerConfig tuned = saved;
  tuned.visit_rate.alpha_min = 0.1;
  LearnerStore store = LearnerStore::open(file, tuned);
  with_started(store, tuned, [&](auto& trainer, const StoreStart& start) {
    CHECK(!start.backup);
    REQUIRE(start.restored);
    CHECK(start.restored->training_episodes == 3);
    REQUIRE(start.restored->notes.size() == 1);
    CHECK_THAT(start.restored->notes[0], Contains("alpha_min was 0 in the file, is 0.1 now"));
    CHECK(trainer.training_episodes() == 3);
    CHECK(trainer.table().values() == on_disk.table.values());
    CHECK(trainer.table().visit_counts() == on_disk.table.visit_counts());
    // Training goes on from the file: the next save counts on.
    run(trainer, 1);
    store.save(trainer);
  });
  CHECK(qrecover::io::load_table(file).meta.training_episodes == 4);
}

TEST_CASE("force_new keeps the old file as FILE.bak and starts a fresh table") {
  ScratchDir dir;
  const fs::path file = dir / "forced.qtable";
  const LearnerConfig c = qrecover::presets::optimized();
  train_into(file, c, 3);
  const std::string old_bytes = slurp(file);
  LearnerStore store = LearnerStore::open(file, c, {StoreUse::train, /*force_new=*/true});
  with_started(store, c, [&](auto& trainer, const StoreStart& start) {
    REQUIRE(start.backup);
    CHECK(*start.backup == dir / "forced.qtable.bak");
    CHECK(!start.restored);
    CHECK(slurp(*start.backup) == old_bytes);
    CHECK(slurp(file) == old_bytes);  // replaced only by the first save
    CHECK(trainer.training_episodes() == 0);
    CHECK(trainer.table().visit_counts().sum() == 0);
    run(trainer, 1);
    store.save(trainer);
  });
  CHECK(qrecover::io::load_table(file).meta.training_episodes == 1);
  CHECK(slurp(dir / "forced.qtable.bak") == old_bytes);
}

TEST_CASE("force_new on a file that does not exist backs nothing up") {
  ScratchDir dir;
  const LearnerConfig c = qrecover::presets::optimized();
  LearnerStore store = LearnerStore::open(dir / "none.qtable", c, {StoreUse::train, true});
  with_started(store, c, [&](auto&, const StoreStart& start) {
    CHECK(!start.backup);
    CHECK(!start.restored);
  });
  CHECK(!fs::exists(dir / "none.qtable.bak"));
}

TEST_CASE("a second training store on one file is refused while the first lives") {
  ScratchDir dir;
  const fs::path file = dir / "one.qtable";
  const LearnerConfig c = qrecover::presets::optimized();
  {
    const LearnerStore first = LearnerStore::open(file, c);
    CHECK_THROWS_AS(LearnerStore::open(file, c), qrecover::io::TableLockedError);
    CHECK_THROWS_WITH(LearnerStore::open(file, c), Contains("one.qtable") && Contains("in use"));
    // Evaluating only reads: it takes no lock and is not refused.
    CHECK_NOTHROW(LearnerStore::open(file, c, {StoreUse::evaluate, false}));
  }
  CHECK_NOTHROW(LearnerStore::open(file, c));  // released with the first store
}

TEST_CASE("save round-trips table, visits, training episodes and the learned trim") {
  ScratchDir dir;
  const fs::path file = dir / "roundtrip.qtable";
  const LearnerConfig c = qrecover::presets::best(0.2);
  qrecover::with_trainer(c, params_of(c), [&](auto& trained) {
    {
      LearnerStore store = LearnerStore::open(file, c);
      store.start(trained);
      run(trained, 3);
      REQUIRE(trained.trim().rate_rad_s() != 0.0);
      store.save(trained);
    }
    return qrecover::with_trainer(c, params_of(c), [&](auto& fresh) {
      LearnerStore store = LearnerStore::open(file, c);
      REQUIRE(store.start(fresh).restored);
      CHECK(fresh.training_episodes() == 3);
      CHECK(fresh.table().values() == trained.table().values());
      CHECK(fresh.table().visit_counts() == trained.table().visit_counts());
      CHECK(fresh.trim().rate_rad_s() == trained.trim().rate_rad_s());
      return 0;
    });
  });
}

TEST_CASE("an evaluation changes what the file holds, so a save after it writes the new trim") {
  // The save rule of both programs (after every episode, evaluations included) rests on this:
  // the learned trim adapts during evaluations too.
  ScratchDir dir;
  const fs::path file = dir / "evaluated.qtable";
  const LearnerConfig c = qrecover::presets::best(0.2);
  LearnerStore store = LearnerStore::open(file, c);
  with_started(store, c, [&](auto& trainer, const StoreStart&) {
    run(trainer, 2);
    store.save(trainer);
    const std::string after_training = slurp(file);
    const double trim_after_training = trainer.trim().rate_rad_s();
    run(trainer, 1, qrecover::EpisodeMode::evaluate);
    REQUIRE(trainer.trim().rate_rad_s() != trim_after_training);
    store.save(trainer);
    CHECK(slurp(file) != after_training);
    CHECK(qrecover::io::load_table(file).meta.trim_rad_s == trainer.trim().rate_rad_s());
    CHECK(qrecover::io::load_table(file).meta.training_episodes == 2);
  });
}

TEST_CASE("an evaluating store loads the file and never writes it") {
  ScratchDir dir;
  const fs::path file = dir / "deployed.qtable";
  const LearnerConfig c = qrecover::presets::best(0.2);
  train_into(file, c, 2);
  const std::string before = slurp(file);
  LearnerStore store = LearnerStore::open(file, c, {StoreUse::evaluate, false});
  with_started(store, c, [&](auto& trainer, const StoreStart& start) {
    REQUIRE(start.restored);
    run(trainer, 2, qrecover::EpisodeMode::evaluate);
    store.save(trainer);
  });
  CHECK(slurp(file) == before);
}

TEST_CASE("save before start and a second start are refused, the file untouched") {
  ScratchDir dir;
  const fs::path file = dir / "early.qtable";
  const LearnerConfig c = qrecover::presets::optimized();
  train_into(file, c, 2);
  const std::string before = slurp(file);
  LearnerStore store = LearnerStore::open(file, c);
  qrecover::with_trainer(c, params_of(c), [&](auto& trainer) {
    CHECK_THROWS_WITH(store.save(trainer), Contains("early.qtable") && Contains("before start"));
    CHECK(slurp(file) == before);
    store.start(trainer);
    CHECK_THROWS_WITH(store.start(trainer), Contains("twice"));
    return 0;
  });
}

TEST_CASE("opening for training removes a temporary file a killed save left, and says which") {
  ScratchDir dir;
  const fs::path file = dir / "stale.qtable";
  const pid_t dead = ::fork();
  if (dead == 0) {
    ::_exit(0);
  }
  REQUIRE(dead > 0);
  REQUIRE(::waitpid(dead, nullptr, 0) == dead);
  const fs::path stale = dir / (".stale.qtable.tmp." + std::to_string(dead) + ".0");
  spit(stale, "half a table\n");
  const LearnerConfig c = qrecover::presets::optimized();
  {
    // Evaluating leaves it: only the lock holder may decide that no save is running.
    const LearnerStore reader = LearnerStore::open(file, c, {StoreUse::evaluate, false});
    CHECK(reader.removed_temporaries().empty());
    CHECK(fs::exists(stale));
  }
  const LearnerStore store = LearnerStore::open(file, c);
  REQUIRE(store.removed_temporaries().size() == 1);
  CHECK(store.removed_temporaries()[0] == stale);
  CHECK(!fs::exists(stale));
}
