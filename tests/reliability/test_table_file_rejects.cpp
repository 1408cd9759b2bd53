// Every way the loader refuses a file, each with the file, the line and the cause named.
#include "reliability_support.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <utility>

using qrecover::io::TableFileError;
using qrecover::testing::reseal;

namespace {

const std::filesystem::path file_name = "robot.qtable";

std::string valid_text() { return qrecover::testing::example_table_text(); }

/// Line number (1-based) of the first line starting with `prefix`.
std::size_t line_of(const std::string& text, const std::string& prefix) {
  std::size_t line = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    if (text.compare(start, prefix.size(), prefix) == 0) {
      return line;
    }
    start = text.find('\n', start);
    if (start == std::string::npos) {
      break;
    }
    ++start;
    ++line;
  }
  FAIL("no line starts with " << prefix);
  return 0;
}

/// The text with the first line starting with `prefix` replaced by `replacement` (without its
/// newline; an empty replacement removes the line), resealed.
std::string edit_line(const std::string& text, const std::string& prefix,
                      const std::string& replacement) {
  const std::size_t start = text.rfind("\n" + prefix) + 1;
  REQUIRE(start != 0);
  const std::size_t end = text.find('\n', start) + 1;
  const std::string line = replacement.empty() ? std::string() : replacement + "\n";
  return reseal(text.substr(0, start) + line + text.substr(end));
}

/// Inserts `line` (plus newline) before the line starting with `before`, resealed.
std::string insert_line(const std::string& text, const std::string& before,
                        const std::string& line) {
  const std::size_t start = text.find("\n" + before) + 1;
  REQUIRE(start != 0);
  return reseal(text.substr(0, start) + line + "\n" + text.substr(start));
}

/// Parses `text`; it must be refused naming the file, `line` and a cause containing `cause`.
void expect_rejected(const std::string& text, std::size_t line, const std::string& cause) {
  try {
    (void)qrecover::io::parse_table(text, file_name);
  } catch (const TableFileError& e) {
    INFO("message: " << e.what());
    CHECK(e.file() == file_name);
    CHECK(e.line() == line);
    CHECK(e.cause().find(cause) != std::string::npos);
    const std::string prefix =
        line == 0 ? file_name.string() + ": " : fmt::format("{}:{}: ", file_name.string(), line);
    CHECK(std::string(e.what()).rfind(prefix, 0) == 0);
    return;
  }
  FAIL("accepted a file that should be refused with: " << cause);
}

}  // namespace

TEST_CASE("the example file is accepted, so every refusal below is due to its one change") {
  const std::string text = valid_text();
  const auto loaded = qrecover::io::parse_table(text, file_name);
  CHECK(loaded.table.states() == 6);
  CHECK(reseal(text) == text);
}

TEST_CASE("empty files, noise and foreign files are refused at the first line") {
  expect_rejected("", 0, "empty");
  expect_rejected("\n", 1, "not a qrecover Q-table file");
  expect_rejected("hello world\n", 1, "not a qrecover Q-table file");
  expect_rejected("{\"q\": [1, 2]}", 1, "found '{\"q\": [1, 2]}'");
  std::string noise;
  qrecover::Rng rng(7);
  for (int i = 0; i < 4096; ++i) {
    noise += static_cast<char>(rng() & 0xFFU);
  }
  expect_rejected(noise, 1, "not a qrecover Q-table file");
  expect_rejected(std::string(1000, '\0'), 1, "found '\\x00\\x00");
}

TEST_CASE("an unknown or malformed format version is refused") {
  const std::string text = valid_text();
  const std::string rest = text.substr(text.find('\n'));
  expect_rejected("qrecover-qtable 2" + rest, 1, "unsupported format version 2");
  expect_rejected("qrecover-qtable 0" + rest, 1, "unsupported format version 0");
  expect_rejected("qrecover-qtable one" + rest, 1, "format version 'one' is not an integer");
  expect_rejected("qrecover-qtable 1.0" + rest, 1, "is not an integer");
  expect_rejected("qrecover-qtable1" + rest, 1, "not a qrecover Q-table file");
}

TEST_CASE("binary bytes, carriage returns and overlong lines are refused with their line") {
  const std::string text = valid_text();
  const std::size_t states_line = line_of(text, "states:");
  std::string with_nul = text;
  with_nul.insert(text.find("states:") + 3, 1, '\0');
  expect_rejected(with_nul, states_line, "binary byte 0x00");
  std::string with_high = text;
  with_high[text.find("config:") + 2] = static_cast<char>(0xC3);
  expect_rejected(with_high, line_of(text, "config:"), "binary byte 0xc3");
  std::string crlf = text;
  crlf.insert(text.find('\n', text.find("states:")), 1, '\r');
  expect_rejected(crlf, states_line, "carriage return");
  const std::string overlong = insert_line(
      text, "states:", "# " + std::string(qrecover::io::table_file_max_line_bytes, 'x'));
  expect_rejected(overlong, states_line, "longer than");
}

TEST_CASE("every truncation of a valid file is refused") {
  const std::string text = valid_text();
  for (std::size_t size = 0; size < text.size(); ++size) {
    INFO("truncated to " << size << " of " << text.size() << " bytes");
    CHECK_THROWS_AS(qrecover::io::parse_table(text.substr(0, size), file_name), TableFileError);
  }
  const std::size_t lines = line_of(text, "crc32:");
  expect_rejected(text.substr(0, text.size() - 1), lines, "checksum line has no line end");
  expect_rejected(text.substr(0, text.rfind("crc32:")), lines - 1,
                  "ends without its checksum line");
  expect_rejected(text.substr(0, text.rfind("crc32:") - 3), lines - 1,
                  "ends in the middle of a line");
}

TEST_CASE("every single-bit flip of a valid file is refused") {
  const std::string text = valid_text();
  std::size_t refused = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (unsigned bit = 0; bit < 8; ++bit) {
      std::string flipped = text;
      flipped[i] = static_cast<char>(static_cast<unsigned char>(text[i]) ^ (1U << bit));
      try {
        (void)qrecover::io::parse_table(flipped, file_name);
        FAIL_CHECK("accepted with bit " << bit << " of byte " << i << " flipped");
      } catch (const TableFileError&) {
        ++refused;
      }
    }
  }
  CHECK(refused == text.size() * 8);
  // A flip inside the body reaches the checksum check and is named as such.
  std::string flipped = text;
  flipped[text.find("q 2:") + 5] ^= 0x01;
  expect_rejected(flipped, line_of(text, "crc32:"), "checksum mismatch");
}

TEST_CASE("data after the checksum line is refused") {
  const std::string text = valid_text();
  const std::size_t crc_line = line_of(text, "crc32:");
  expect_rejected(text + "garbage\n", crc_line + 1, "trailing data after the checksum line");
  expect_rejected(text + "\n", crc_line + 1, "1 more bytes");
  expect_rejected(text + text, crc_line + 1, "trailing data");
  expect_rejected(text + "x", crc_line + 1, "trailing data");
  expect_rejected(text + std::string(3, '\0'), crc_line + 1, "binary byte 0x00");
}

TEST_CASE("a malformed checksum line is refused") {
  const std::string text = valid_text();
  const std::string body = text.substr(0, text.rfind("crc32:"));
  const std::size_t crc_line = line_of(text, "crc32:");
  expect_rejected(body + "crc32: 1234\n", crc_line, "malformed checksum line");
  expect_rejected(body + "crc32: 0123456789\n", crc_line, "malformed checksum line");
  expect_rejected(body + "crc32: DEADBEEF\n", crc_line, "8 lowercase hex digits");
  expect_rejected(body + "crc32:deadbeef\n", crc_line, "malformed checksum line");
  expect_rejected(body + "crc32: deadbeef\n", crc_line,
                  "checksum mismatch: the file says deadbeef");
}

TEST_CASE("every required key must be present exactly once") {
  const std::string text = valid_text();
  for (const char* key :
       {"library_version", "config", "training_episodes", "states", "actions", "bin_edges_rad"}) {
    INFO(key);
    const std::string prefix = std::string(key) + ":";
    const std::string removed = edit_line(text, prefix, "");
    if (std::string(key) == "bin_edges_rad") {
      expect_rejected(removed, 0, fmt::format("missing line '{}: ...'", key));
    } else {  // a header key: the next record stands where it should be
      expect_rejected(removed, line_of(text, prefix),
                      fmt::format("expected '{}: ...', found", key));
    }
    const std::string duplicated = insert_line(
        text, "q 0:",
        text.substr(text.find(prefix), text.find('\n', text.find(prefix)) - text.find(prefix)));
    expect_rejected(
        duplicated, line_of(duplicated, "q 0:") - 1,
        fmt::format("duplicate key '{}' (first given on line {})", key, line_of(text, prefix)));
  }
  expect_rejected(insert_line(text, "q 0:", "hyperparameter gamma: 0.9"), line_of(text, "q 0:"),
                  "duplicate key 'hyperparameter gamma'");
  expect_rejected(insert_line(text, "q 1:", "q 00: 1 2 3"), line_of(text, "q 1:"),
                  "state index: '00' has a leading zero (the saver writes 0)");
}

TEST_CASE("missing, extra and out-of-range rows are refused") {
  const std::string text = valid_text();
  expect_rejected(edit_line(text, "q 2:", ""), 0,
                  "missing line 'q 2: ...' (the file declares states: 6)");
  expect_rejected(edit_line(text, "visits 5:", ""), 0, "missing line 'visits 5: ...'");
  expect_rejected(edit_line(text, "action 0:", ""), 0, "missing line 'action 0: ...'");
  expect_rejected(insert_line(text, "crc32:", "q 6: 1 2 3"), line_of(text, "crc32:"),
                  "'q 6' is out of range: the file declares states: 6");
  expect_rejected(insert_line(text, "crc32:", "action 3: 0 0"), line_of(text, "crc32:"),
                  "'action 3' is out of range");
  expect_rejected(edit_line(text, "states:", "states: 4"), line_of(text, "q 4:"),
                  "'q 4' is out of range");
}

TEST_CASE("malformed lines and unknown keys are refused") {
  const std::string text = valid_text();
  const std::size_t states_at = line_of(text, "states:");
  expect_rejected(insert_line(text, "states:", "colour: blue"), states_at,
                  "expected 'states: ...', found 'colour': a table file starts with "
                  "library_version, config, training_episodes, states and actions, in this order");
  expect_rejected(edit_line(text, "states:", "states:6"), states_at,
                  "expected a blank after 'states:'");
  expect_rejected(edit_line(text, "states:", "states 1: 6"), states_at,
                  "expected 'states: ...', found 'states 1'");
  // After the header.
  const std::size_t at = line_of(text, "bin_edges_rad:");
  expect_rejected(insert_line(text, "bin_edges_rad:", "colour: blue"), at, "unknown key 'colour'");
  expect_rejected(insert_line(text, "bin_edges_rad:", "just words"), at, "expected 'key: value'");
  expect_rejected(insert_line(text, "bin_edges_rad:", "bin edges rad: 1"), at,
                  "unknown key 'bin edges rad'");
  expect_rejected(edit_line(text, "q 1:", "q: 1 2 3"), line_of(text, "q 1:"),
                  "key 'q' needs an index");
  expect_rejected(edit_line(text, "q 1:", "q x: 1 2 3"), line_of(text, "q 1:"),
                  "state index: 'x' is not a non-negative integer");
  expect_rejected(insert_line(text, "bin_edges_rad:", "hyperparameter bad.name!: 1"), at,
                  "hyperparameter name 'bad.name!' must be non-empty");
  expect_rejected(insert_line(text, "bin_edges_rad:", "hyperparameter : 1"), at,
                  "hyperparameter name '' must be non-empty");
  expect_rejected(insert_line(text, "bin_edges_rad:", "hyperparameter bad name: 1"), at,
                  "unknown key 'hyperparameter bad name'");
  expect_rejected(edit_line(text, "config:", "config:"), line_of(text, "config:"),
                  "config name '' must be non-empty");
  expect_rejected(edit_line(text, "library_version:", "library_version:"),
                  line_of(text, "library_version:"), "library_version must be non-empty");
}

TEST_CASE("counts and dimensions must be consistent") {
  const std::string text = valid_text();
  const std::size_t states_at = line_of(text, "states:");
  expect_rejected(edit_line(text, "states:", "states: 0"), states_at, "states must be >= 1");
  expect_rejected(edit_line(text, "actions:", "actions: 0"), line_of(text, "actions:"),
                  "actions must be >= 1");
  expect_rejected(edit_line(text, "states:", "states: six"), states_at,
                  "states: 'six' is not a non-negative integer");
  expect_rejected(edit_line(text, "states:", "states: 99999999999999999999999"), states_at,
                  "is too large");
  expect_rejected(edit_line(text, "states:", "states: 60"), 0, "missing line 'q 6: ...'");
  expect_rejected(edit_line(text, "q 3:", "q 3: 1 2"), line_of(text, "q 3:"),
                  "q 3: expected 3 values (actions: 3), found 2");
  expect_rejected(edit_line(text, "q 3:", "q 3: 1 2 3 4"), line_of(text, "q 3:"), "found 4");
  expect_rejected(edit_line(text, "visits 1:", "visits 1:"), line_of(text, "visits 1:"),
                  "visits 1: expected 3 counts (actions: 3), found 0");
  expect_rejected(edit_line(text, "action 1:", "action 1: 0.2"), line_of(text, "action 1:"),
                  "action 1: expected 2 numbers");
  expect_rejected(edit_line(text, "bin_edges_rad:", "bin_edges_rad: -0.1 0.1 0.2"),
                  line_of(text, "bin_edges_rad:"), "6 states are not a multiple of it");
  expect_rejected(edit_line(text, "bin_edges_rad:", "bin_edges_rad: 0.1 0.1 0.2 0.3 0.4"),
                  line_of(text, "bin_edges_rad:"), "bin edge 1 = 0.1 is not greater than edge 0");
  // Without bin edges the state count is not tied to them.
  CHECK_NOTHROW(
      qrecover::io::parse_table(edit_line(text, "bin_edges_rad:", "bin_edges_rad:"), file_name));
}

TEST_CASE("non-finite and malformed numbers are refused with where they are") {
  const std::string text = valid_text();
  const std::size_t q_at = line_of(text, "q 2:");
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "infinity", "nan(0x1)"}) {
    INFO(bad);
    expect_rejected(edit_line(text, "q 2:", fmt::format("q 2: 0 {} 1", bad)), q_at,
                    fmt::format("Q(2, 1): '{}' is not a finite number", bad));
  }
  expect_rejected(edit_line(text, "q 2:", "q 2: 0 1e999 1"), q_at,
                  "Q(2, 1): '1e999' is out of the range of a double");
  expect_rejected(edit_line(text, "q 2:", "q 2: 0 1.5.2 1"), q_at, "'1.5.2' is not a number");
  expect_rejected(edit_line(text, "q 2:", "q 2: 0 0x10 1"), q_at, "'0x10' is not a number");
  expect_rejected(edit_line(text, "q 2:", "q 2: 0 +1 1"), q_at, "'+1' is not a number");
  expect_rejected(edit_line(text, "bin_edges_rad:", "bin_edges_rad: nan"),
                  line_of(text, "bin_edges_rad:"), "bin edge 0: 'nan' is not a finite number");
  expect_rejected(edit_line(text, "action 2:", "action 2: inf 0"), line_of(text, "action 2:"),
                  "action 2 linear: 'inf' is not a finite number");
  expect_rejected(edit_line(text, "action 2:", "action 2: 0.2 nan"), line_of(text, "action 2:"),
                  "action 2 angular: 'nan' is not a finite number");
}

TEST_CASE("visit counts must be non-negative integers") {
  const std::string text = valid_text();
  const std::size_t at = line_of(text, "visits 4:");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 1 -1 2"), at,
                  "visit count (4, 1): '-1' is negative");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 1 1.5 2"), at,
                  "visit count (4, 1): '1.5' is not a non-negative integer");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 1 2 1e3"), at,
                  "visit count (4, 2): '1e3' is not a non-negative integer");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: nan 1 2"), at,
                  "'nan' is not a non-negative integer");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 18446744073709551616 1 2"), at,
                  "is too large");
  expect_rejected(edit_line(text, "training_episodes:", "training_episodes: -3"),
                  line_of(text, "training_episodes:"), "training_episodes: '-3' is negative");
  // The largest count is kept exactly.
  // Counters stop at 2^53 (no training gets there, so one read from a file never wraps when
  // training goes on); the largest count is kept exactly.
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 18446744073709551615 1 2"), at,
                  "visit count (4, 0): '18446744073709551615' is too large (at most "
                  "9007199254740992)");
  expect_rejected(edit_line(text, "visits 4:", "visits 4: 9007199254740993 1 2"), at,
                  "is too large");
  expect_rejected(edit_line(text, "training_episodes:", "training_episodes: 18446744073709551615"),
                  line_of(text, "training_episodes:"),
                  "training_episodes: '18446744073709551615' is too large (at most "
                  "9007199254740992)");
  const auto loaded = qrecover::io::parse_table(
      edit_line(text, "visits 4:", "visits 4: 9007199254740992 1 2"), file_name);
  CHECK(loaded.table.visits(4, 0) == qrecover::io::table_file_max_count);
  CHECK(qrecover::io::parse_table(
            edit_line(text, "training_episodes:", "training_episodes: 9007199254740992"), file_name)
            .meta.training_episodes == qrecover::io::table_file_max_count);
}

TEST_CASE("load_table names the file when it cannot be read") {
  qrecover::testing::ScratchDir dir;
  try {
    (void)qrecover::io::load_table(dir / "absent.qtable");
    FAIL("loaded a missing file");
  } catch (const TableFileError& e) {
    CHECK(e.file() == dir / "absent.qtable");
    CHECK_THAT(e.what(),
               Catch::Contains("absent.qtable") && Catch::Contains("No such file or directory"));
  }
  try {
    (void)qrecover::io::load_table(dir.path());
    FAIL("loaded a directory");
  } catch (const TableFileError& e) {
    CHECK_THAT(e.what(), Catch::Contains("is a directory"));
  }
  qrecover::testing::spit(dir / "empty.qtable", "");
  CHECK_THROWS_WITH(qrecover::io::load_table(dir / "empty.qtable"),
                    Catch::Contains("empty.qtable") && Catch::Contains("empty (0 bytes)"));
}

TEST_CASE("the lane's damage record is refused unless it is three finite numbers, spread >= 0") {
  const std::string text =
      insert_line(valid_text(), "bin_edges_rad:", "lane_damage_rad_s: -0.26 0.27 0.05");
  const std::size_t at = line_of(text, "lane_damage_rad_s:");
  const qrecover::io::LoadedTable loaded = qrecover::io::parse_table(text, file_name);
  REQUIRE(loaded.meta.lane_damage.has_value());
  CHECK(loaded.meta.lane_damage->rate_rad_s == -0.26);
  CHECK(loaded.meta.lane_damage->turn_rad_s == 0.27);
  CHECK(loaded.meta.lane_damage->spread_rad_s == 0.05);
  const std::pair<const char*, const char*> refused[] = {
      {"-0.26 0.27", "lane_damage_rad_s needs 3 numbers"},
      {"-0.26 nan 0.05", "lane_damage_rad_s turn rate: 'nan' is not a finite number"},
      {"-0.26 0.27 -0.05", "its spread (the third) >= 0"}};
  for (const auto& [value, cause] : refused) {
    INFO(value);
    expect_rejected(
        edit_line(text, "lane_damage_rad_s:", std::string("lane_damage_rad_s: ") + value), at,
        cause);
  }
}
