// A table file's stored settings held against the bounds of their flags: a value no flag accepts
// (an edit, resealed) would otherwise be used, or clamped, without a word.
#pragma once

#include "qrecover/config/learner_fields.hpp"
#include "qrecover/geometry/angles.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_records.hpp"
#include "qrecover/io/table_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string_view>
#include <type_traits>

namespace qrecover::io::detail {

/// Every number or count among `records`' hyperparameters within its field's bounds, and the
/// learned trim within the trim limit stored beside it (or the largest its flag allows).
inline void check_stored_bounds(const TableMeta& meta, const Records& records,
                                const std::filesystem::path& file) {
  double trim_limit_deg_s = 0.0;
  bool trim_limit_stored = false;
  for_each_learner_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::size_t>) {
      if (f.name.record == nullptr) {
        return;
      }
      const std::string_view record = f.name.record;
      if (record == "trim_limit_deg_s" && !trim_limit_stored) {
        trim_limit_deg_s = f.bounds.hi;
      }
      for (const auto& [name, line] : records.hyperparameter_order) {
        if (name != record || line.value == "off") {
          continue;
        }
        const double value = parse_finite(line.value, file, line.line, record);
        if (!f.bounds.contains(value)) {
          fail(file, line.line,
               fmt::format("{} = {} is outside {}, the bounds of {}", record, line.value,
                           f.bounds.text(), f.name.flag != nullptr ? f.name.flag : record));
        }
        if (record == "trim_limit_deg_s") {
          trim_limit_deg_s = value;
          trim_limit_stored = true;
        }
      }
    }
  });
  if (std::abs(meta.trim_rad_s) > deg_to_rad(trim_limit_deg_s)) {
    const auto trim = records.scalars.find("trim_rad_s");
    fail(file, trim != records.scalars.end() ? trim->second.line : 0,
         fmt::format("trim_rad_s {} ({:g} deg/s) is beyond the trim limit of +-{:g} deg/s{}",
                     meta.trim_rad_s, rad_to_deg(meta.trim_rad_s), trim_limit_deg_s,
                     trim_limit_stored ? "" : " (the most --trim-limit-deg-s allows)"));
  }
}

}  // namespace qrecover::io::detail
