// Route files: a CSV of waypoints, one a line, `x,y` in metres with an optional third column
// `corner_radius_m` (0 or absent: turn in place at that corner). The route is closed when the
// last point equals the first. A '#' starts a comment to the end of the line; blank lines are
// skipped; the first line may be the header `x,y` or `x,y,corner_radius_m`. Every error names
// the file, the line and the value at fault. The format: docs/routes.md.
#pragma once

#include "qrecover/error.hpp"
#include "qrecover/geometry/named_routes.hpp"
#include "qrecover/geometry/route.hpp"
#include "qrecover/io/file_error.hpp"
#include "qrecover/io/read_file.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_text.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace qrecover::io {

/// A route file could not be read or understood.
class RouteFileError : public FileError {
public:
  using FileError::FileError;
};

inline constexpr std::size_t route_file_max_bytes = std::size_t{1} << 20;

namespace detail {

/// A finite decimal number, the whole field; `what` names the column in the error.
inline double parse_route_number(std::string_view field, const std::filesystem::path& file,
                                 std::size_t line, std::string_view what) {
  double value = 0.0;
  const char* const end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    throw RouteFileError(
        file, line, fmt::format("{} '{}' is out of the range of a double", what, excerpt(field)));
  }
  if (ec != std::errc() || ptr != end) {
    throw RouteFileError(file, line, fmt::format("{} '{}' is not a number", what, excerpt(field)));
  }
  if (!std::isfinite(value)) {
    throw RouteFileError(file, line,
                         fmt::format("{} '{}' is not a finite number", what, excerpt(field)));
  }
  return value;
}

}  // namespace detail

/// The waypoints of a route file's text and the line each came from; `file` names it in errors.
struct RouteFileWaypoints {
  std::vector<RouteWaypoint> waypoints;
  std::vector<std::size_t> lines;  ///< 1-based line of each waypoint
};

inline RouteFileWaypoints parse_route_waypoints(std::string_view text,
                                                const std::filesystem::path& file) {
  RouteFileWaypoints out;
  std::size_t line = 0;
  bool header_allowed = true;
  while (!text.empty()) {
    ++line;
    const std::size_t newline = text.find('\n');
    std::string_view content = text.substr(0, newline);
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
    if (!content.empty() && content.back() == '\r') {
      content.remove_suffix(1);  // CR LF line ends
    }
    content = detail::trim_blanks(content.substr(0, content.find('#')));
    if (content.empty()) {
      continue;
    }
    if (header_allowed && (content == "x,y" || content == "x,y,corner_radius_m")) {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    std::string_view fields[3];
    std::size_t count = 0;
    for (std::string_view rest = content;; ++count) {
      const std::size_t comma = rest.find(',');
      if (count < 3) {
        fields[count] = detail::trim_blanks(rest.substr(0, comma));
      }
      if (comma == std::string_view::npos) {
        ++count;
        break;
      }
      rest.remove_prefix(comma + 1);
    }
    if (count < 2 || count > 3) {
      throw RouteFileError(file, line,
                           fmt::format("'{}' has {} field(s): expected x,y or "
                                       "x,y,corner_radius_m",
                                       detail::excerpt(content), count));
    }
    RouteWaypoint w;
    w.point.x = detail::parse_route_number(fields[0], file, line, "x");
    w.point.y = detail::parse_route_number(fields[1], file, line, "y");
    if (count == 3) {
      w.corner_radius_m = detail::parse_route_number(fields[2], file, line, "corner_radius_m");
    }
    out.waypoints.push_back(w);
    out.lines.push_back(line);
  }
  return out;
}

/// The route of a route file's text; errors name `file` and the line.
inline Route parse_route(std::string_view text, const std::filesystem::path& file) {
  const RouteFileWaypoints parsed = parse_route_waypoints(text, file);
  if (parsed.waypoints.size() < 2) {
    throw RouteFileError(
        file, 0,
        fmt::format("holds {} waypoint(s): a route needs at least 2", parsed.waypoints.size()));
  }
  try {
    return Route::from_waypoints(parsed.waypoints);
  } catch (const RouteWaypointError& e) {
    const RouteWaypoint& w = parsed.waypoints[e.index()];
    throw RouteFileError(file, parsed.lines[e.index()],
                         fmt::format("waypoint x {}, y {}, corner_radius_m {}: {}", w.point.x,
                                     w.point.y, w.corner_radius_m, e.cause()));
  }
}

/// Reads the route file `file` (a regular file of at most route_file_max_bytes).
inline Route load_route(const std::filesystem::path& file) {
  return parse_route(read_file(file, route_file_max_bytes), file);
}

/// The route `name_or_file` names: one of route_names (named_routes.hpp), else a route file
/// (load_route). One that is neither is refused listing the names.
inline Route load_route_or_named(const std::string& name_or_file) {
  for (const auto name : route_names) {
    if (name_or_file == name) {
      return named_route(name_or_file);
    }
  }
  std::error_code ec;
  if (!std::filesystem::exists(name_or_file, ec)) {
    throw InvalidParameter(fmt::format("invalid route '{}': neither a route name ({}) nor a file",
                                       name_or_file, fmt::join(route_names, ", ")));
  }
  return load_route(name_or_file);
}

}  // namespace qrecover::io
