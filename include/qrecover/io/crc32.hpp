// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320): the checksum that ends a table file.
// Same function as zlib's crc32(), so `python3 -c "import zlib; ..."` can recompute it by hand.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace qrecover::io {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() noexcept {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t byte = 0; byte < 256; ++byte) {
    std::uint32_t crc = byte;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 1U) != 0U ? (crc >> 1U) ^ 0xEDB88320U : crc >> 1U;
    }
    table[byte] = crc;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> crc32_table = make_crc32_table();
}  // namespace detail

/// Continues a CRC-32 over more bytes: crc32_update(crc32_update(0, a), b) == crc32(a + b).
constexpr std::uint32_t crc32_update(std::uint32_t crc, std::string_view bytes) noexcept {
  crc = ~crc;
  for (const char c : bytes) {
    crc = detail::crc32_table[(crc ^ static_cast<unsigned char>(c)) & 0xFFU] ^ (crc >> 8U);
  }
  return ~crc;
}

constexpr std::uint32_t crc32(std::string_view bytes) noexcept { return crc32_update(0, bytes); }

static_assert(crc32("123456789") == 0xCBF43926U, "CRC-32 check value");

}  // namespace qrecover::io
