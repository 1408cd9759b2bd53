// One rule for what a valid table file is (issue 12): the saver never writes what the loader
// refuses (item 5), the loader's memory is bounded by what the header's sizes allow (item 6),
// counters stop at 2^53 instead of wrapping (item 10), and the loader accepts what the saver
// writes, with blanks (spaces or tabs) aside, and nothing else (item 11).
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <sys/resource.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

using qrecover::io::TableFileError;
using qrecover::testing::reseal;
using qrecover::testing::run_in_child;
using qrecover::testing::ScratchDir;
using qrecover::testing::slurp;
using qrecover::testing::spit;

namespace {

const std::filesystem::path file_name = "robot.qtable";

std::string valid_text() { return qrecover::testing::example_table_text(); }

/// Replaces the first occurrence of `from` (which must exist) and reseals.
std::string edited(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return reseal(text.substr(0, at) + to + text.substr(at + from.size()));
}

void expect_refused(const std::string& text, const std::string& cause) {
  try {
    (void)qrecover::io::parse_table(text, file_name);
    FAIL("accepted; expected: " << cause);
  } catch (const TableFileError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Catch::Contains(cause));
  }
}

qrecover::io::TableMeta meta_with_actions(std::size_t actions) {
  qrecover::io::TableMeta meta;
  meta.config_name = "wide";
  meta.actions.assign(actions, qrecover::VelocityCommand{-2.2250738585072014e-308, 1e-300});
  return meta;
}

}  // namespace

TEST_CASE("no number the saver writes is longer than table_file_max_number_chars") {
  std::mt19937_64 rng(7);
  std::size_t longest = 0;
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t bits = rng();
    double x = 0;
    std::memcpy(&x, &bits, sizeof x);
    if (std::isfinite(x)) {
      longest = std::max(longest, fmt::format("{}", x).size());
    }
  }
  for (const double x : {-2.2250738585072014e-308, -1.7976931348623157e308, -4.9e-324,
                         -0.00012345678901234567, -1234567890123456.7}) {
    longest = std::max(longest, fmt::format("{}", x).size());
  }
  CHECK(longest == qrecover::io::table_file_max_number_chars);
  CHECK(fmt::format("{}", qrecover::io::table_file_max_count).size() <
        qrecover::io::table_file_max_number_chars);
}

TEST_CASE("the widest table the rule allows saves and loads; one action more is refused (5)") {
  ScratchDir dir;
  const std::size_t max = qrecover::io::table_file_max_actions;
  qrecover::io::DynamicTable table(1, max);
  for (std::size_t a = 0; a < max; ++a) {
    table.set_value(0, a, -2.2250738585072014e-308);  // the longest numbers there are
    table.set_visits(0, a, qrecover::io::table_file_max_count);
  }
  const auto file = dir / "wide.qtable";
  qrecover::io::save_table(file, meta_with_actions(max), table);
  const auto loaded = qrecover::io::load_table(file);
  CHECK(loaded.table.actions() == max);
  CHECK(loaded.table.visits(0, max - 1) == qrecover::io::table_file_max_count);

  qrecover::io::DynamicTable wider(1, max + 1);
  try {
    qrecover::io::save_table(dir / "wider.qtable", meta_with_actions(max + 1), wider);
    FAIL("saved a table with more actions than the loader takes");
  } catch (const TableFileError& e) {
    CHECK_THAT(e.what(), Catch::Contains("40001 actions are more than a table file holds"));
  }
  CHECK_FALSE(std::filesystem::exists(dir / "wider.qtable"));
  // The loader refuses the same, for the same reason.
  CHECK(qrecover::io::table_size_problem(1, max + 1));
  CHECK(qrecover::io::table_size_problem(30'000'000, 1));
  CHECK_FALSE(qrecover::io::table_size_problem(1'000'000, 9));
  CHECK(qrecover::io::table_file_size_limit(~std::uint64_t{0}, ~std::uint64_t{0}) ==
        ~std::uint64_t{0});  // saturates
}

TEST_CASE("a learner config whose table no file can hold is found before training (5)") {
  qrecover::LearnerConfig config = qrecover::presets::by_name("basic");
  CHECK_FALSE(qrecover::io::learner_file_problem(config));
  config.actions_deg_s.clear();
  for (std::size_t a = 0; a <= qrecover::io::table_file_max_actions; ++a) {
    config.actions_deg_s.push_back(-100.0 + 0.001 * static_cast<double>(a));
  }
  const auto problem = qrecover::io::learner_file_problem(config);
  REQUIRE(problem);
  CHECK_THAT(*problem, Catch::Contains("config 'basic'") &&
                           Catch::Contains("40001 actions are more than a table file holds"));
  config = qrecover::presets::by_name("basic");
  config.name = std::string(300, 'x');
  CHECK(qrecover::io::learner_file_problem(config));
}

TEST_CASE("a file padded beyond what its header allows is refused after reading 64 KiB (6)") {
  ScratchDir dir;
  const std::string text = valid_text();
  const auto padded = dir / "padded.qtable";
  const std::size_t crc_at = text.rfind("crc32: ");
  spit(padded, reseal(text.substr(0, crc_at) + std::string(16u << 20, '\n') + text.substr(crc_at)));
  // In a child, so that its peak memory is its own.
  const auto child = run_in_child([&](std::string& message) {
    ::rusage before{};
    ::getrusage(RUSAGE_SELF, &before);
    try {
      (void)qrecover::io::load_table(padded);
      message = "loaded";
      return 1;
    } catch (const TableFileError& e) {
      message = e.what();
    }
    ::rusage after{};
    ::getrusage(RUSAGE_SELF, &after);
    message += fmt::format("|grew {} KiB", after.ru_maxrss - before.ru_maxrss);
    // Less than the 16 MiB file (reading it whole used 16x that for its lines); a sanitizer
    // build's allocator takes a few MiB of its own.
    return after.ru_maxrss - before.ru_maxrss < 12 * 1024 ? 0 : 2;  // KiB
  });
  INFO(child.message);
  CHECK(child.exited_with(0));
  CHECK_THAT(child.message,
             Catch::StartsWith(padded.string()) &&
                 Catch::Contains("more than a table of 6 states x 3 actions may take"));
  // The same rule in memory.
  expect_refused(slurp(padded), "more than a table of 6 states x 3 actions may take");
  // Comments within the limit are a hand edit the docs allow.
  const auto commented = dir / "commented.qtable";
  spit(commented,
       reseal(text.substr(0, crc_at) + std::string(1u << 20, '#') + "\n" + text.substr(crc_at)));
  CHECK(qrecover::io::load_table(commented).table.states() == 6);
}

TEST_CASE("a header declaring an impossible table is refused without reading the rest (6)") {
  ScratchDir dir;
  const std::string text = valid_text();
  const std::size_t crc_at = text.rfind("crc32: ");
  const std::string huge = edited(text, "states: 6", "states: 9007199254740992");
  const auto file = dir / "huge.qtable";
  spit(file, reseal(huge.substr(0, huge.rfind("crc32: ")) + std::string(8u << 20, '\n') +
                    text.substr(crc_at)));
  CHECK_THROWS_WITH(qrecover::io::load_table(file),
                    Catch::StartsWith(file.string()) &&
                        Catch::Contains("9007199254740992 states x 3 actions are more than a table "
                                        "file holds"));
  // A damaged header in a file too big for any table with it: refused by the header.
  const auto broken = dir / "broken.qtable";
  spit(broken, std::string("qrecover-qtable 1\nlibrary_version: 0.1.0\nconfig: x\n") +
                   std::string(4u << 20, '\n') + "crc32: 00000000\n");
  CHECK_THROWS_WITH(qrecover::io::load_table(broken),
                    Catch::Contains("no header") && Catch::Contains("in the first 65536 bytes"));
  // A header found only after 64 KiB of comments in a big file: the same.
  const auto late = dir / "late.qtable";
  spit(late, "qrecover-qtable 1\n" + std::string(70000, '#') + "\n" + text.substr(18) +
                 std::string(3u << 20, '\n'));
  CHECK_THROWS_WITH(qrecover::io::load_table(late), Catch::Contains("no header"));
  // Small damaged files are still reported by the checksum, as before.
  const auto flipped = dir / "flipped.qtable";
  std::string damaged = text;
  damaged[damaged.find("states: 6") + 8] = '7';
  spit(flipped, damaged);
  CHECK_THROWS_WITH(qrecover::io::load_table(flipped), Catch::Contains("checksum mismatch"));
}

TEST_CASE("counters in a file stop at 2^53, so training never wraps them (10)") {
  const std::string text = valid_text();
  expect_refused(edited(text, "training_episodes: 120", "training_episodes: 18446744073709551615"),
                 "training_episodes: '18446744073709551615' is too large (at most "
                 "9007199254740992)");
  expect_refused(edited(text, "visits 1: 100", "visits 1: 18446744073709551615"),
                 "visit count (1, 0): '18446744073709551615' is too large (at most "
                 "9007199254740992)");
  // The saver saturates at the same limit: what it writes loads.
  qrecover::io::DynamicTable table(6, 3);
  table.set_visits(2, 1, ~std::uint64_t{0});
  auto meta = qrecover::testing::example_meta(2, 3);
  meta.training_episodes = ~std::size_t{0};
  const auto loaded = qrecover::io::parse_table(qrecover::io::format_table(meta, table), file_name);
  CHECK(loaded.table.visits(2, 1) == qrecover::io::table_file_max_count);
  CHECK(loaded.meta.training_episodes == qrecover::io::table_file_max_count);
}

TEST_CASE("the loader refuses bytes the saver never writes (11)") {
  const std::string text = valid_text();
  expect_refused(edited(text, "qrecover-qtable 1", "qrecover-qtable 01"),
                 "format version '01' is not an integer in plain decimal");
  expect_refused(edited(text, "q 3:", "q 03:"), "state index: '03' has a leading zero");
  expect_refused(edited(text, "action 1:", "action 01:"), "action index: '01' has a leading zero");
  expect_refused(edited(text, "states: 6", "states: 06"), "states: '06' has a leading zero");
  expect_refused(edited(text, "visits 1: 100", "visits 1: 0100"),
                 "visit count (1, 0): '0100' has a leading zero (the saver writes 100)");
  const std::string q3 =
      text.substr(text.find("q 3: "), text.find('\n', text.find("q 3: ")) - text.find("q 3: "));
  for (const auto& [token, shortest] : std::vector<std::pair<std::string, std::string>>{
           {"3.", "3"}, {"3.0", "3"}, {"03", "3"}, {"3e0", "3"}, {"0.3e1", "3"}}) {
    INFO(token);
    expect_refused(edited(text, q3, "q 3: " + token + q3.substr(q3.find(' ', 5))),
                   fmt::format("Q(3, 0): '{}' is not written as the saver writes numbers (its "
                               "shortest form, '{}')",
                               token, shortest));
  }
  expect_refused(edited(text, "q 0: 0 ", "q 0: .0 "), "Q(0, 0): '.0' is not written as the saver");
  expect_refused(edited(text, "q 0: 0 ", "q 0: 0.00 "), "its shortest form, '0'");
}

TEST_CASE("blanks are spaces or tabs, anywhere the saver writes one or none (11)") {
  const std::string text = valid_text();
  const auto reference = qrecover::io::parse_table(text, file_name);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"q 3: ", "q\t3:\t"},
           {"q 3: ", "\t q  3 :  "},
           {"visits 2: ", "visits 2:\t\t"},
           {"config: optimized", "config:\toptimized \t"},
           {"# q S:", "  \t# q S:"},
           {"\n# visits", "\n \t\n# visits"}}) {
    INFO(from << " -> " << to);
    const auto loaded = qrecover::io::parse_table(edited(text, from, to), file_name);
    CHECK(loaded.table.values() == reference.table.values());
    CHECK(loaded.table.visit_counts() == reference.table.visit_counts());
    CHECK(loaded.meta.config_name == "optimized");
  }
  expect_refused(edited(text, "states: 6", "states:6"), "expected a blank after 'states:'");
}
