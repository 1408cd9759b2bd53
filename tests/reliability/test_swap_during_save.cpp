// The file locked and loaded is the file saved (issue 23, item 2): a name swapped for a symbolic
// link, another file or none at the last instant of a save (SaveStep::replacing, right before the
// rename) is refused naming the file, what was swapped in stays untouched, nothing of ours is left.
// The folder held open defeats a parent folder swapped for a link. Each swap is made by the test
// seam at a fixed step: no timing decides the outcome.
#include "reliability_support.hpp"
#include "store_support.hpp"

#include <qrecover/config/presets.hpp>
#include <qrecover/config/with_trainer.hpp>
#include <qrecover/io/learner_store.hpp>

#include <catch2/catch.hpp>

#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>

using Catch::Matchers::Contains;
using qrecover::io::SaveStep;
using qrecover::io::SaveTarget;
using qrecover::testing::entry_count;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;
using qrecover::testing::spit;
namespace fs = std::filesystem;

namespace {

// The seam is a function pointer, so the swap to make is a global.
std::function<void()> swap_now;

void swap_at_replacing(SaveStep step) {
  if (step == SaveStep::replacing && swap_now) {
    std::exchange(swap_now, nullptr)();
  }
}

/// While alive, `swap` runs once, when the next save reaches SaveStep::replacing.
struct SwapAtReplacing {
  explicit SwapAtReplacing(std::function<void()> swap) {
    swap_now = std::move(swap);
    qrecover::io::save_step_hook = swap_at_replacing;
  }
  SwapAtReplacing(const SwapAtReplacing&) = delete;
  SwapAtReplacing& operator=(const SwapAtReplacing&) = delete;
  ~SwapAtReplacing() {
    qrecover::io::save_step_hook = nullptr;
    swap_now = nullptr;
  }
  bool happened() const { return !swap_now; }
};

/// What `ln -s TARGET F.sym && mv -T F.sym F` does: F becomes the link in one rename.
void swap_for_link(const fs::path& file, const fs::path& target) {
  const fs::path staged = file.string() + ".sym";
  fs::create_symlink(target, staged);
  fs::rename(staged, file);
}

/// No RENAME_EXCHANGE here, as on some network file systems: the fallback is taken.
int no_renameat2(int, const char*, int, const char*, unsigned) {
  errno = EINVAL;
  return -1;
}

struct NoRenameat2 {
  NoRenameat2() { qrecover::io::renameat2_hook = no_renameat2; }
  NoRenameat2(const NoRenameat2&) = delete;
  NoRenameat2& operator=(const NoRenameat2&) = delete;
  ~NoRenameat2() { qrecover::io::renameat2_hook = nullptr; }
};

/// The rename done, then the process killed before anything else (in a child).
int exit_after_rename(int from_dir, const char* from, int to_dir, const char* to, unsigned flags) {
  if (::renameat2(from_dir, from, to_dir, to, flags) == 0) {
    ::_exit(42);
  }
  return -1;
}

/// `save(file)` over F with F swapped for a link to a decoy at the last instant: refused naming
/// F, the link and the decoy as they were, nothing else left; then refused again.
template <class Save>
void check_link_swap_refused(const fs::path& dir, const std::string& name, Save&& save) {
  const fs::path file = dir / name;
  spit(file, "old table\n");
  spit(dir / "decoy", "my decoy\n");
  {
    const SwapAtReplacing swap([&] { swap_for_link(file, "decoy"); });
    CHECK_THROWS_WITH(save(file), Contains(file.string()) &&
                                      Contains("was replaced by a symbolic link to 'decoy'") &&
                                      Contains("refusing to save over it"));
    CHECK(swap.happened());
  }
  CHECK(fs::is_symlink(file));
  CHECK(fs::read_symlink(file) == "decoy");
  CHECK(slurp(dir / "decoy") == "my decoy\n");
  CHECK(entry_count(dir) == 2);  // F (the link) and the decoy: no temporary, no old file
}

/// A training store on `file`: one episode trained and saved, then `then(save_next)`, where
/// save_next() trains one more episode and saves it.
template <class Then>
void train_saved_once(const fs::path& file, Then&& then) {
  const qrecover::LearnerConfig c = qrecover::presets::optimized();
  auto store = qrecover::io::LearnerStore::open(file, c);
  qrecover::with_trainer(c, qrecover::trainer_params(c, {}, 11), [&](auto& trainer) {
    store.start(trainer);
    const auto save_next = [&] {
      qrecover::testing::run_toy_episodes(trainer, 1);
      store.save(trainer);
    };
    save_next();
    then(save_next);
    return 0;
  });
}

}  // namespace

TEST_CASE("a name swapped for a symbolic link just before the rename is refused, the link kept") {
  ScratchDir dir;
  std::optional<SaveTarget> target;
  check_link_swap_refused(dir.path(), "F", [&](const fs::path& file) {
    target.emplace(file);
    target->replace("new table\n");
  });
  // The next save is refused too: the name still holds another file than the one held.
  CHECK_THROWS_WITH(target->replace("newer\n"), Contains("symbolic link to 'decoy'"));
  CHECK(slurp(dir / "decoy") == "my decoy\n");
}

TEST_CASE("write_file_atomically (every output) refuses a swap at the last instant too") {
  ScratchDir dir;
  check_link_swap_refused(dir.path(), "out.csv", [](const fs::path& file) {
    qrecover::io::write_file_atomically(file, "new\n");
  });
}

TEST_CASE("a name swapped for another file just before the rename is refused, that file kept") {
  ScratchDir dir;
  const fs::path file = dir / "F";
  spit(file, "old table\n");
  spit(dir / "other", "someone's file\n");
  SaveTarget target(file);
  const SwapAtReplacing swap([&] { fs::rename(dir / "other", file); });
  CHECK_THROWS_WITH(target.replace("new table\n"),
                    Contains(file.string()) && Contains("was replaced by another file"));
  CHECK(slurp(file) == "someone's file\n");
  CHECK(entry_count(dir.path()) == 1);
}

TEST_CASE("a new name taken just before the rename is refused; one removed is not recreated") {
  ScratchDir dir;
  const fs::path file = dir / "F";
  {
    SaveTarget target(file);  // no file yet: the save must create it, not replace one
    const SwapAtReplacing swap([&] { spit(file, "created meanwhile\n"); });
    CHECK_THROWS_WITH(target.replace("new table\n"), Contains("was created by another program"));
    CHECK(slurp(file) == "created meanwhile\n");
    CHECK(entry_count(dir.path()) == 1);
  }
  {
    SaveTarget target(file);
    const SwapAtReplacing swap([&] { fs::remove(file); });
    CHECK_THROWS_WITH(target.replace("new table\n"), Contains("was removed"));
    CHECK(entry_count(dir.path()) == 0);
  }
}

TEST_CASE("saves through one target go on while the name holds what the last save wrote") {
  ScratchDir dir;
  const fs::path file = dir / "F";
  spit(file, "v0\n");
  fs::create_hard_link(file, dir / "F.bak");  // what --force-new's backup is
  SaveTarget target(file);
  target.replace("v1\n");
  target.replace("v2\n");
  CHECK(slurp(file) == "v2\n");
  CHECK(slurp(dir / "F.bak") == "v0\n");  // the old file keeps its other name
  CHECK(entry_count(dir.path()) == 2);
}

TEST_CASE("a kill right after the exchange leaves the old file as a temporary the lock removes") {
  ScratchDir dir;
  const fs::path file = dir / "F";
  spit(file, "old table\n");
  const auto child = qrecover::testing::run_in_child([&](std::string&) {
    qrecover::io::renameat2_hook = exit_after_rename;
    qrecover::io::write_file_atomically(file, "new table\n");
    return 1;  // the save finished without its rename
  });
  INFO(child.message);
  REQUIRE(child.exited_with(42));
  CHECK(slurp(file) == "new table\n");
  REQUIRE(entry_count(dir.path()) == 2);  // F and the old table under a temporary's name
  const auto lock = qrecover::io::TableLock::acquire(file);
  REQUIRE(lock.removed_temporaries().size() == 1);
  CHECK(entry_count(dir.path()) == 2);  // F and F.lock
  CHECK(slurp(file) == "new table\n");
}

TEST_CASE("a parent folder swapped for a link is defeated: the save goes to the folder held") {
  ScratchDir dir;
  fs::create_directory(dir / "robot");
  fs::create_directory(dir / "decoy");
  const fs::path file = dir / "robot" / "F";
  spit(file, "old table\n");
  spit(dir / "decoy" / "F", "decoy's F\n");
  SaveTarget target(file);
  fs::rename(dir / "robot", dir / "robot.moved");
  fs::create_directory_symlink("decoy", dir / "robot");
  target.replace("new table\n");
  CHECK(slurp(dir / "robot.moved" / "F") == "new table\n");
  CHECK(slurp(dir / "decoy" / "F") == "decoy's F\n");
  CHECK(entry_count(dir / "decoy") == 1);
}

TEST_CASE("without renameat2 the name is checked, then renamed over (the fallback)") {
  ScratchDir dir;
  const fs::path file = dir / "F";
  const NoRenameat2 fallback;
  SaveTarget fresh(file);
  fresh.replace("v1\n");  // a new file
  fresh.replace("v2\n");  // and over it
  CHECK(slurp(file) == "v2\n");
  spit(dir / "decoy", "my decoy\n");
  {
    // A swap before the check is refused here too; the decoy is never written.
    const SwapAtReplacing swap([&] { swap_for_link(file, "decoy"); });
    CHECK_THROWS_WITH(fresh.replace("v3\n"), Contains("was replaced by a symbolic link"));
  }
  CHECK(slurp(dir / "decoy") == "my decoy\n");
  CHECK(fs::is_symlink(file));
  CHECK(entry_count(dir.path()) == 2);
  SaveTarget created(dir / "G");
  const SwapAtReplacing swap([&] { spit(dir / "G", "created meanwhile\n"); });
  CHECK_THROWS_WITH(created.replace("v1\n"), Contains("was created by another program"));
  CHECK(slurp(dir / "G") == "created meanwhile\n");
}

TEST_CASE("a learner store refuses a table swapped for a link at the last instant of a save") {
  // The ROS learner node and qrecover-sim train save through LearnerStore: this is their path.
  ScratchDir dir;
  const fs::path file = dir / "magni.qtable";
  spit(dir / "decoy", "my decoy\n");
  train_saved_once(file, [&](const auto& save_next) {
    {
      const SwapAtReplacing swap([&] { swap_for_link(file, "decoy"); });
      CHECK_THROWS_WITH(save_next(),
                        Contains(file.string()) && Contains("symbolic link to 'decoy'") &&
                            Contains("the table trained since the last save is not saved"));
    }
    CHECK(fs::is_symlink(file));
    CHECK(slurp(dir / "decoy") == "my decoy\n");
    CHECK_THROWS_WITH(save_next(), Contains("symbolic link to 'decoy'"));
    CHECK(slurp(dir / "decoy") == "my decoy\n");
  });
}

TEST_CASE("a learner store saves into the folder it locked when a parent is swapped for a link") {
  ScratchDir dir;
  fs::create_directory(dir / "robot");
  fs::create_directory(dir / "decoy");
  const fs::path file = dir / "robot" / "magni.qtable";
  train_saved_once(file, [&](const auto& save_next) {
    fs::rename(dir / "robot", dir / "robot.moved");
    fs::create_directory_symlink("decoy", dir / "robot");
    save_next();  // the lock file and the table are looked at in the folder held
  });
  CHECK(qrecover::io::load_table(dir / "robot.moved" / "magni.qtable").meta.training_episodes == 2);
  CHECK(fs::is_empty(dir / "decoy"));
}
