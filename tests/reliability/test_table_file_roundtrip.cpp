// Save -> load gives back exactly what was saved; require_compatible names every difference.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

using qrecover::io::TableFileError;

namespace {

std::uint64_t bits_of(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

double double_from_bits(std::uint64_t bits) {
  double x = 0.0;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

/// Awkward doubles first (signed zero, subnormals, extremes), then random bit patterns.
std::vector<double> awkward_doubles(std::size_t count, std::uint64_t seed) {
  using limits = std::numeric_limits<double>;
  std::vector<double> out = {0.0,
                             -0.0,
                             limits::denorm_min(),
                             -limits::denorm_min(),
                             limits::min(),
                             limits::max(),
                             limits::lowest(),
                             limits::epsilon(),
                             0.1,
                             1.0 / 3.0,
                             -2.5e-300,
                             123456789.0123456789};
  qrecover::Rng rng(seed);
  while (out.size() < count) {
    const double x = double_from_bits(rng());
    if (std::isfinite(x)) {
      out.push_back(x);
    }
  }
  return out;
}

template <class Table>
void fill_awkward(Table& table, std::uint64_t seed) {
  const std::vector<double> values = awkward_doubles(table.states() * table.actions(), seed);
  qrecover::Rng rng(seed + 1);
  std::size_t i = 0;
  for (std::size_t s = 0; s < table.states(); ++s) {
    for (std::size_t a = 0; a < table.actions(); ++a) {
      table.set_value(s, a, values[i++]);
      table.set_visits(s, a,
                       i == 1 ? qrecover::io::table_file_max_count
                              : (rng() >> (rng() % 64)) % (qrecover::io::table_file_max_count + 1));
    }
  }
}

template <class A, class B>
void require_bit_identical(const A& saved, const B& loaded) {
  REQUIRE(loaded.states() == saved.states());
  REQUIRE(loaded.actions() == saved.actions());
  std::size_t differing = 0;
  for (std::size_t s = 0; s < saved.states(); ++s) {
    for (std::size_t a = 0; a < saved.actions(); ++a) {
      differing += bits_of(saved.value(s, a)) != bits_of(loaded.value(s, a)) ? 1U : 0U;
      differing += saved.visits(s, a) != loaded.visits(s, a) ? 1U : 0U;
    }
  }
  CHECK(differing == 0);
}

void require_same_meta(const qrecover::io::TableMeta& a, const qrecover::io::TableMeta& b) {
  CHECK(a.config_name == b.config_name);
  CHECK(a.state_count == b.state_count);
  CHECK(a.action_count == b.action_count);
  CHECK(a.training_episodes == b.training_episodes);
  CHECK(a.hyperparameters == b.hyperparameters);
  REQUIRE(a.bin_edges_rad.size() == b.bin_edges_rad.size());
  for (std::size_t i = 0; i < a.bin_edges_rad.size(); ++i) {
    CHECK(bits_of(a.bin_edges_rad[i]) == bits_of(b.bin_edges_rad[i]));
  }
  REQUIRE(a.actions.size() == b.actions.size());
  for (std::size_t i = 0; i < a.actions.size(); ++i) {
    CHECK(bits_of(a.actions[i].linear) == bits_of(b.actions[i].linear));
    CHECK(bits_of(a.actions[i].angular) == bits_of(b.actions[i].angular));
  }
}

/// The running meta of a Trainer<> (seed encoder and actions), as a program resuming from a
/// file would build it.
qrecover::io::TableMeta trainer_meta(const qrecover::Trainer<>& trainer) {
  qrecover::io::TableMeta meta;
  meta.config_name = "optimized";
  meta.state_count = trainer.table().states();
  meta.action_count = trainer.table().actions();
  const auto& edges = trainer.encoder().binner().edges();
  meta.bin_edges_rad.assign(edges.begin(), edges.end());
  const auto& commands = trainer.actions().commands();
  meta.actions.assign(commands.begin(), commands.end());
  meta.hyperparameters = {{"gamma", "0"}};
  meta.training_episodes = trainer.training_episodes();
  return meta;
}

}  // namespace

TEST_CASE("CRC-32 matches the standard check values") {
  CHECK(qrecover::io::crc32("") == 0x00000000U);
  CHECK(qrecover::io::crc32("123456789") == 0xCBF43926U);
  CHECK(qrecover::io::crc32("The quick brown fox jumps over the lazy dog") == 0x414FA339U);
  CHECK(qrecover::io::crc32_update(qrecover::io::crc32("12345"), "6789") == 0xCBF43926U);
}

TEST_CASE("a fixed-size seed table round-trips bit for bit, meta included") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "seed.qtable";
  qrecover::SeedQTable table;
  fill_awkward(table, 11);
  qrecover::io::TableMeta meta = qrecover::testing::example_meta(10, 9);
  meta.state_count = 10;
  const auto binner = qrecover::seed_binner();
  meta.bin_edges_rad.assign(binner.edges().begin(), binner.edges().end());
  qrecover::io::save_table(file, meta, table);

  const auto loaded = qrecover::io::load_table(file);
  require_bit_identical(table, loaded.table);
  require_same_meta(meta, loaded.meta);
  CHECK(loaded.meta.library_version == qrecover::version_string);

  qrecover::SeedQTable back;
  qrecover::io::copy_table(loaded.table, back);
  require_bit_identical(table, back);
  CHECK_NOTHROW(qrecover::io::require_compatible(loaded.meta, meta, file));
}

TEST_CASE("a dynamic table round-trips bit for bit, and saving is deterministic") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "dynamic.qtable";
  qrecover::io::DynamicTable table(7 * 13, 13);
  fill_awkward(table, 12);
  const auto meta = qrecover::testing::example_meta(7, 13);
  qrecover::io::save_table(file, meta, table);
  const std::string first = qrecover::testing::slurp(file);
  const auto loaded = qrecover::io::load_table(file);
  require_bit_identical(table, loaded.table);
  require_same_meta(meta, loaded.meta);

  // Saving what was loaded writes the same bytes: nothing drifts across save/load cycles.
  qrecover::io::save_table(file, loaded.meta, loaded.table);
  CHECK(qrecover::testing::slurp(file) == first);
  CHECK(qrecover::testing::entry_count(dir.path()) == 1);  // no temporary file left
}

TEST_CASE("a table learnt by the trainer resumes exactly") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "trainer.qtable";
  qrecover::Trainer<> trainer(qrecover::TrainerParams{});
  fill_awkward(trainer.table(), 13);
  trainer.set_training_episodes(57);
  const auto meta = trainer_meta(trainer);
  CHECK(meta.bin_edges_rad.size() == 9);
  CHECK(meta.actions.size() == 9);
  qrecover::io::save_table(file, meta, trainer.table());

  qrecover::Trainer<> resumed(qrecover::TrainerParams{});
  const auto loaded = qrecover::io::load_table(file);
  qrecover::io::require_compatible(loaded.meta, trainer_meta(resumed), file);
  qrecover::io::copy_table(loaded.table, resumed.table());
  resumed.set_training_episodes(loaded.meta.training_episodes);
  require_bit_identical(trainer.table(), resumed.table());
  CHECK(resumed.training_episodes() == 57);
}

TEST_CASE("the saver refuses meta that does not describe the table, writing nothing") {
  qrecover::testing::ScratchDir dir;
  const auto file = dir / "refused.qtable";
  qrecover::io::DynamicTable table(6, 3);
  const auto good = qrecover::testing::example_meta(2, 3);
  auto refused = [&](const qrecover::io::TableMeta& meta, const std::string& cause) {
    try {
      qrecover::io::save_table(file, meta, table);
      FAIL("saved with bad meta: " << cause);
    } catch (const TableFileError& e) {
      INFO(e.what());
      CHECK(e.file() == file);
      CHECK_THAT(e.what(), Catch::Contains(cause) && Catch::Contains("refusing to save"));
    }
    CHECK(qrecover::testing::entry_count(dir.path()) == 0);
  };
  auto meta = good;
  meta.actions.pop_back();
  refused(meta, "the meta lists 2 actions, the table has 3");
  meta = good;
  meta.state_count = 5;
  refused(meta, "the meta says 5 states, the table has 6");
  meta = good;
  meta.action_count = 4;
  refused(meta, "the meta says 4 actions, the table has 3");
  meta = good;
  meta.config_name = "";
  refused(meta, "config name");
  meta = good;
  meta.config_name = "two\nlines";
  refused(meta, "config name");
  meta = good;
  meta.bin_edges_rad = {0.2, 0.1};
  refused(meta, "bin edge 1 = 0.1 is not greater than edge 0 = 0.2");
  meta = good;
  meta.bin_edges_rad = {std::numeric_limits<double>::quiet_NaN()};
  refused(meta, "bin edge 0 = nan is not finite");
  meta = good;
  meta.bin_edges_rad = {0.0, 0.1, 0.2};
  refused(meta, "3 bin edges make 4 angle bins, but 6 states are not a multiple of it");
  meta = good;
  meta.actions[1].angular = std::numeric_limits<double>::infinity();
  refused(meta, "action 1 = (0.2, inf) is not finite");
  meta = good;
  meta.hyperparameters.emplace_back("gamma", "0.9");
  refused(meta, "hyperparameter 'gamma' is given twice");
  meta = good;
  meta.hyperparameters.emplace_back("with space", "1");
  refused(meta, "hyperparameter name 'with space'");
  meta = good;
  meta.hyperparameters.emplace_back("padded", " 1");
  refused(meta, "hyperparameter padded = ' 1'");
}

TEST_CASE("require_compatible names every difference with the running configuration") {
  const auto running = qrecover::testing::example_meta(2, 3);
  const std::filesystem::path file = "old.qtable";
  auto refused = [&](const qrecover::io::TableMeta& in_file, const std::string& cause) {
    try {
      qrecover::io::require_compatible(in_file, running, file);
      FAIL("accepted: " << cause);
    } catch (const TableFileError& e) {
      INFO(e.what());
      CHECK(e.file() == file);
      CHECK_THAT(e.what(), Catch::StartsWith("old.qtable: ") && Catch::Contains(cause));
    }
  };
  CHECK_NOTHROW(qrecover::io::require_compatible(running, running, file));
  auto meta = running;
  meta.state_count = 8;
  refused(meta, "the file has 8 states, the running config 6");
  meta = running;
  meta.action_count = 4;
  meta.actions.push_back({0.2, 1.0});
  refused(meta, "the file has 4 actions, the running config 3");
  meta = running;
  meta.bin_edges_rad[0] = std::nextafter(meta.bin_edges_rad[0], 1.0);
  refused(meta, "bin edge 0 is");
  meta = running;
  meta.bin_edges_rad.push_back(1.0);
  refused(meta, "the file has 2 bin edges, the running config 1");
  meta = running;
  meta.actions[2].linear = 0.3;
  refused(meta, "action 2 is (0.3 m/s,");
  // Every action at another speed: one difference, the speed, with what to do about it.
  meta = running;
  for (auto& action : meta.actions) {
    action.linear = 0.1;
  }
  refused(meta,
          "the table was learnt at 0.1 m/s, the running config drives at 0.2 m/s (a table holds "
          "one speed: run at the table's speed to go on with it, or learn a new table for the new "
          "one)");
  // The speeds as data, for a program to name its own setting (the ROS node's ~speed).
  const auto speed_of = [&](const qrecover::io::TableMeta& in_file) {
    try {
      qrecover::io::require_compatible(in_file, running, file);
    } catch (const qrecover::io::TableMismatchError& e) {
      return e.speed_change();
    }
    FAIL("accepted");
    return std::optional<qrecover::io::SpeedChange>();
  };
  const auto speed = speed_of(meta);
  REQUIRE(speed);
  CHECK(speed->in_file_m_s == 0.1);
  CHECK(speed->running_m_s == 0.2);
  meta.actions[1].angular = 0.5;  // and a turn rate too: named as well
  refused(meta,
          "drives at 0.2 m/s (a table holds one speed: run at the table's speed to go on "
          "with it, or learn a new table for the new one); action 1 is (0.1 m/s, 0.5 rad/s)");
  meta = running;
  meta.config_name = "seed";
  refused(meta, "the file was trained with config 'seed', the running config is 'optimized'");
  CHECK(!speed_of(meta));
  // All differences at once, in one message.
  meta.state_count = 8;
  refused(meta, "'optimized'; the file has 8 states");

  // Hyperparameters and versions are notes, not errors.
  meta = running;
  meta.hyperparameters[0].second = "0.9";
  meta.library_version = "0.0.1";
  CHECK_NOTHROW(qrecover::io::require_compatible(meta, running, file));
  const auto notes = qrecover::io::compatibility_notes(meta, running);
  REQUIRE(notes.size() == 2);
  CHECK(notes[0] == "hyperparameter gamma was 0.9 in the file, is 0.5 now");
  CHECK_THAT(notes[1], Catch::Contains("written by qrecover 0.0.1"));
}

TEST_CASE("copy_table refuses a table of another size") {
  qrecover::io::DynamicTable from(6, 3);
  qrecover::SeedQTable to;
  CHECK_THROWS_WITH(qrecover::io::copy_table(from, to),
                    Catch::Contains("6 x 3 table does not fit a 10 x 9"));
}
