// Copying a loaded table into the running trainer's table type.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/io/table_meta.hpp"

#include <fmt/format.h>

#include <cstddef>

namespace qrecover::io {

/// Copies a loaded table into a table of the running type (fixed or dynamic sizes). Checks only
/// that the sizes fit; whether the values mean the same (bin edges, actions, config) is
/// require_compatible's job, to be called first.
template <class Table>
void copy_table(const DynamicTable& from, Table& to) {
  if (from.states() != to.states() || from.actions() != to.actions()) {
    throw InvalidInput(
        fmt::format("invalid input copy_table: a {} x {} table does not fit a {} x {} "
                    "table",
                    from.states(), from.actions(), to.states(), to.actions()));
  }
  for (std::size_t s = 0; s < from.states(); ++s) {
    for (std::size_t a = 0; a < from.actions(); ++a) {
      to.set_value(s, a, from.value(s, a));
      to.set_visits(s, a, from.visits(s, a));
    }
  }
}

}  // namespace qrecover::io
