// Route files: what they may hold, and every refusal naming the file, the line and the value.
#include <qrecover/geometry/angles.hpp>
#include <qrecover/geometry/route.hpp>
#include <qrecover/io/route_file.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

using qrecover::pi;
using qrecover::Route;
using qrecover::io::load_route;
using qrecover::io::parse_route;
using qrecover::io::RouteFileError;

namespace {
Route parse(const std::string& text) { return parse_route(text, "r.csv"); }

/// The message of the RouteFileError that parsing `text` throws ("" if none).
std::string refusal(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const RouteFileError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("A route file: header, comments, blank lines, CRLF, the optional radius") {
  const Route r = parse(
      "# the rounded square\r\n"
      "x,y,corner_radius_m\r\n"
      "\n"
      "0, 0, 0.5   # start\r\n"
      "4,0,0.5\n"
      "  4 ,\t4,0.5\n"
      "0,4,0.5\n"
      "0,0\n");
  CHECK(r.closed());
  CHECK(r.length() == Approx(12.0 + pi));
  CHECK(r.corners().empty());
  const Route open = parse("x,y\n0,0\n2,0\n2,-1.5\n");
  CHECK_FALSE(open.closed());
  CHECK(open.length() == Approx(3.5));
  REQUIRE(open.corners().size() == 1);
  CHECK(open.corners()[0].heading_out == Approx(-pi / 2.0));
}

TEST_CASE("Route file refusals name the file, the line and the value") {
  CHECK(refusal("0,0\n1\n") == "r.csv:2: '1' has 1 field(s): expected x,y or x,y,corner_radius_m");
  CHECK(refusal("0,0\n1,2,3,4\n") ==
        "r.csv:2: '1,2,3,4' has 4 field(s): expected x,y or x,y,corner_radius_m");
  CHECK(refusal("0,0\n\n1,a\n") == "r.csv:3: y 'a' is not a number");
  CHECK(refusal("0,0\n1,\n") == "r.csv:2: y '' is not a number");
  CHECK(refusal("nan,0\n1,0\n") == "r.csv:1: x 'nan' is not a finite number");
  CHECK(refusal("0,0\n1,inf\n") == "r.csv:2: y 'inf' is not a finite number");
  CHECK(refusal("0,0\n1e999,0\n") == "r.csv:2: x '1e999' is out of the range of a double");
  CHECK(refusal("0,0\n1,0,x\n2,2\n") == "r.csv:2: corner_radius_m 'x' is not a number");
  CHECK(refusal("0,0\n1 2,0\n") == "r.csv:2: x '1 2' is not a number");
  CHECK(refusal("x,y\n# nothing\n") == "r.csv: holds 0 waypoint(s): a route needs at least 2");
  CHECK(refusal("3,4\n") == "r.csv: holds 1 waypoint(s): a route needs at least 2");
  // A header is only allowed first.
  CHECK(refusal("0,0\nx,y\n") == "r.csv:2: x 'x' is not a number");
  // The route's own rules, at the waypoint's line.
  CHECK_THAT(refusal("0,0\n# a comment\n1,0\n1,0\n"),
             Catch::StartsWith("r.csv:4: waypoint x 1, y 0, corner_radius_m 0: repeats the "
                               "previous point"));
  CHECK_THAT(refusal("0,0\n1,0,-1\n1,1\n"),
             Catch::StartsWith("r.csv:2: waypoint x 1, y 0, corner_radius_m -1: the corner "
                               "radius must be >= 0"));
  CHECK_THAT(refusal("0,0\n4,0,2.5\n4,4,2.5\n0,4\n"),
             Catch::StartsWith("r.csv:3: waypoint x 4, y 4, corner_radius_m 2.5: the corner "
                               "arcs need 5 m of the 4 m between points 1 and 2"));
  CHECK_THAT(refusal("0,0,1\n4,0\n4,4\n"),
             Catch::StartsWith("r.csv:1: waypoint x 0, y 0, corner_radius_m 1: an open "
                               "route's end"));
}

TEST_CASE("load_route reads a regular file and refuses what is not one") {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("qrecover_route_file_test_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "square.csv";
  {
    std::ofstream out(file);
    out << "0,0\n4,0\n4,4\n0,4\n0,0\n";
  }
  const Route square = load_route(file);
  CHECK(square.closed());
  CHECK(square.corners().size() == 4);
  CHECK_THROWS_WITH(load_route(dir), Catch::StartsWith(dir.string() + ": is a directory"));
  CHECK_THROWS_AS(load_route(dir / "missing.csv"), qrecover::io::FileError);
  {
    std::ofstream out(file);
    out << "0,0\n0,0\n";
  }
  CHECK_THROWS_WITH(load_route(file), Catch::StartsWith(file.string() + ":2: waypoint"));
  std::filesystem::remove_all(dir);
}
