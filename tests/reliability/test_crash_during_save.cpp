// A save stopped at each of its steps (io::SaveStep), by _exit as a crash would stop it or by an
// exception, leaves the file byte-identical to the old one or to the complete new one, and the
// file loads. Which one is known exactly: the old bytes until the rename, the new ones after.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

using qrecover::io::SaveStep;
using qrecover::testing::run_in_child;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;

namespace {

constexpr SaveStep all_steps[] = {
    SaveStep::temp_created, SaveStep::partly_written, SaveStep::written,         SaveStep::synced,
    SaveStep::replacing,    SaveStep::renamed,        SaveStep::directory_synced};
constexpr int stopped_exit_code = 42;

const char* name_of(SaveStep step) {
  switch (step) {
    case SaveStep::temp_created:
      return "temp_created";
    case SaveStep::partly_written:
      return "partly_written";
    case SaveStep::written:
      return "written";
    case SaveStep::synced:
      return "synced";
    case SaveStep::replacing:
      return "replacing";
    case SaveStep::renamed:
      return "renamed";
    case SaveStep::directory_synced:
      return "directory_synced";
  }
  return "?";
}

/// Version v of a table file: every entry and the episode count depend on v.
qrecover::io::DynamicTable version_table(std::uint64_t v) {
  qrecover::io::DynamicTable table(6, 3);
  for (std::size_t s = 0; s < table.states(); ++s) {
    for (std::size_t a = 0; a < table.actions(); ++a) {
      table.set_value(s, a, static_cast<double>(v) * 1000.0 + static_cast<double>(s) + a / 8.0);
      table.set_visits(s, a, v + s + a);
    }
  }
  return table;
}

qrecover::io::TableMeta version_meta(std::uint64_t v) {
  auto meta = qrecover::testing::example_meta(2, 3);
  meta.training_episodes = static_cast<std::size_t>(v);
  return meta;
}

void save_version(const std::filesystem::path& file, std::uint64_t v) {
  qrecover::io::save_table(file, version_meta(v), version_table(v));
}

// The hooks are plain functions (the seam is a function pointer), so they read globals.
SaveStep stop_at = SaveStep::temp_created;
std::vector<SaveStep> steps_seen;

void exit_at_stop(SaveStep step) {
  if (step == stop_at) {
    ::_exit(stopped_exit_code);  // no destructors, no cleanup: like a kill
  }
}

struct SimulatedFailure {};

void throw_at_stop(SaveStep step) {
  if (step == stop_at) {
    throw SimulatedFailure{};
  }
}

void record_step(SaveStep step) { steps_seen.push_back(step); }

bool renamed_by(SaveStep step) {
  return step == SaveStep::renamed || step == SaveStep::directory_synced;
}

/// The files in `dir` other than `file` (temporaries a stopped save left behind).
std::vector<std::filesystem::path> others_in(const std::filesystem::path& dir,
                                             const std::filesystem::path& file) {
  std::vector<std::filesystem::path> out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path() != file) {
      out.push_back(entry.path());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("a save passes through every step, in order") {
  ScratchDir dir;
  steps_seen.clear();
  qrecover::io::save_step_hook = record_step;
  save_version(dir / "table.qtable", 1);
  qrecover::io::save_step_hook = nullptr;
  CHECK(steps_seen == std::vector<SaveStep>(std::begin(all_steps), std::end(all_steps)));
}

TEST_CASE("a crash at any step of a save leaves the old file or the complete new one") {
  for (const SaveStep step : all_steps) {
    INFO("crash (_exit) at step " << name_of(step));
    ScratchDir dir;
    const auto file = dir / "table.qtable";
    save_version(file, 1);
    const std::string old_bytes = slurp(file);
    const std::string new_bytes = qrecover::io::format_table(version_meta(2), version_table(2));
    REQUIRE(old_bytes != new_bytes);

    const auto child = run_in_child([&](std::string&) {
      stop_at = step;
      qrecover::io::save_step_hook = exit_at_stop;
      save_version(file, 2);
      return 1;  // the save finished without reaching `step`
    });
    INFO(child.message);
    REQUIRE(child.exited_with(stopped_exit_code));

    CHECK(slurp(file) == (renamed_by(step) ? new_bytes : old_bytes));
    CHECK(qrecover::io::load_table(file).meta.training_episodes == (renamed_by(step) ? 2U : 1U));

    // Before the rename the temporary is left behind; it is never the file that is loaded, and
    // once fully written it is the complete new table (docs/reliability.md, recovering by hand).
    const auto left = others_in(dir.path(), file);
    CHECK(left.size() == (renamed_by(step) ? 0U : 1U));
    for (const auto& temporary : left) {
      const std::string held = slurp(temporary);
      if (step == SaveStep::written || step == SaveStep::synced || step == SaveStep::replacing) {
        CHECK(held == new_bytes);
        CHECK_NOTHROW(qrecover::io::load_table(temporary));
      } else {
        CHECK(held.size() < new_bytes.size());
        CHECK(new_bytes.compare(0, held.size(), held) == 0);
        CHECK_THROWS_AS(qrecover::io::load_table(temporary), qrecover::io::TableFileError);
      }
    }
  }
}

TEST_CASE("a save that fails at any step removes its temporary and leaves a loadable file") {
  for (const SaveStep step : all_steps) {
    INFO("exception at step " << name_of(step));
    ScratchDir dir;
    const auto file = dir / "table.qtable";
    save_version(file, 1);
    const std::string old_bytes = slurp(file);
    const std::string new_bytes = qrecover::io::format_table(version_meta(2), version_table(2));

    const auto child = run_in_child([&](std::string& message) {
      stop_at = step;
      qrecover::io::save_step_hook = throw_at_stop;
      try {
        save_version(file, 2);
      } catch (const SimulatedFailure&) {
        return stopped_exit_code;
      }
      message = "the save finished without reaching the step";
      return 1;
    });
    INFO(child.message);
    REQUIRE(child.exited_with(stopped_exit_code));

    CHECK(slurp(file) == (renamed_by(step) ? new_bytes : old_bytes));
    CHECK_NOTHROW(qrecover::io::load_table(file));
    CHECK(others_in(dir.path(), file).empty());
  }
}

TEST_CASE("a backup is a hard link made in one step: nothing copied, nothing partial") {
  ScratchDir dir;
  const auto file = dir / "table.qtable";
  save_version(file, 1);
  const std::string old_bytes = slurp(file);
  // No save step is reached (no temporary copy to crash in) ...
  const auto child = run_in_child([&](std::string&) {
    qrecover::io::save_step_hook = [](SaveStep) { ::_exit(stopped_exit_code); };
    (void)qrecover::io::backup_file(file);
    return 0;
  });
  INFO(child.message);
  REQUIRE(child.exited_with(0));
  // ... and the backup is the file itself under a second name: link() makes it whole or not.
  const auto backup = dir / "table.qtable.bak";
  CHECK(std::filesystem::equivalent(file, backup));
  CHECK(slurp(backup) == old_bytes);
  CHECK(others_in(dir.path(), backup).size() == 1);  // the file; no temporary left
  // The next save replaces the name, not the file: the backup keeps the old table.
  save_version(file, 2);
  CHECK_FALSE(std::filesystem::equivalent(file, backup));
  CHECK(slurp(backup) == old_bytes);
  CHECK(qrecover::io::backup_file(file) == dir / "table.qtable.bak.1");
  CHECK(slurp(dir / "table.qtable.bak.1") == slurp(file));
}
