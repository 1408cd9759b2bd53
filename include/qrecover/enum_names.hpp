// The one way to name an enum's values: a table of {value, name} per enum, returned by a
// names_of(E) overload beside the enum (found by argument-dependent lookup). Printing, parsing
// and the lists of choices all read that table.
//
//   enum class Colour { red, green };
//   inline constexpr KindName<Colour> colour_names[] = {{Colour::red, "red"},
//                                                       {Colour::green, "green"}};
//   inline constexpr const auto& names_of(Colour /*tag*/) noexcept { return colour_names; }
//   inline const char* to_string(Colour c) noexcept { return kind_name(c); }
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace qrecover {

/// A value of an enum and its name.
template <class Kind>
struct KindName {
  Kind kind;
  const char* name;
};

/// The name of `kind`; "?" for a value its table does not list.
template <class Kind>
const char* kind_name(Kind kind) noexcept {
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    if (entry.kind == kind) {
      return entry.name;
    }
  }
  return "?";
}

/// The value called `name`; nullopt when none is.
template <class Kind>
std::optional<Kind> parse_kind(std::string_view name) noexcept {
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    if (name == entry.name) {
      return entry.kind;
    }
  }
  return std::nullopt;
}

/// Every name of an enum, in the table's order.
template <class Kind>
std::vector<std::string> kind_names() {
  std::vector<std::string> out;
  for (const KindName<Kind>& entry : names_of(Kind{})) {
    out.emplace_back(entry.name);
  }
  return out;
}

}  // namespace qrecover
