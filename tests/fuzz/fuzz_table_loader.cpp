// libFuzzer target for the table-file loader. Any input must either be refused with a
// TableFileError or load into a table that saves back to a file parsing to the same table;
// anything else (a crash, a sanitizer report, another exception, a leak) is a finding.
//
// Random bytes rarely carry a valid CRC-32, which would keep the fuzzer at the checksum check;
// so each input is also parsed with a correct checksum line appended.
#include "qrecover/io/table_file.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace {

void check_one(std::string_view text) {
  std::optional<qrecover::io::LoadedTable> loaded;
  try {
    loaded = qrecover::io::parse_table(text, "fuzz-input");
  } catch (const qrecover::io::TableFileError&) {
    return;  // refused: the expected outcome for almost every input
  }
  // Accepted: it must save (no exception may escape from here) and save again identically.
  const std::string saved = qrecover::io::format_table(loaded->meta, loaded->table);
  const qrecover::io::LoadedTable reloaded = qrecover::io::parse_table(saved, "fuzz-resaved");
  if (qrecover::io::format_table(reloaded.meta, reloaded.table) != saved ||
      reloaded.table.values() != loaded->table.values() ||
      reloaded.table.visit_counts() != loaded->table.visit_counts()) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_one(text);
  std::string sealed(text);
  sealed += fmt::format("crc32: {:08x}\n", qrecover::io::crc32(text));
  check_one(sealed);
  return 0;
}
