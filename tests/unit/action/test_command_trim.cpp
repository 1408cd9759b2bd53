#include <qrecover/action/command_trim.hpp>
#include <qrecover/error.hpp>

#include <catch2/catch.hpp>

#include <limits>

using qrecover::CommandTrim;
using qrecover::InvalidParameter;
using qrecover::TrimParams;
using qrecover::VelocityCommand;

TEST_CASE("a trim of gain 0 never moves") {
  CommandTrim trim;
  trim.adapt(0.1, 0.0, 0.2);
  CHECK(trim.rate_rad_s() == 0.0);
  const VelocityCommand c{0.2, 0.3};
  CHECK(trim.apply(c) == c);
}

TEST_CASE("the trim integrates the cross-track near the line, turning towards it") {
  CommandTrim trim(TrimParams{2.0, 0.1, 0.5});
  trim.adapt(0.01, 0.05, 0.2);  // left of the path: turn clockwise
  CHECK(trim.rate_rad_s() == Approx(-2.0 * 0.01 * 0.2));
  trim.adapt(-0.03, -0.05, 0.2);  // right of it: counter-clockwise
  CHECK(trim.rate_rad_s() == Approx(2.0 * 0.02 * 0.2));
  const VelocityCommand sent = trim.apply({0.2, 0.1});
  CHECK(sent.linear == 0.2);
  CHECK(sent.angular == Approx(0.1 + trim.rate_rad_s()));
}

TEST_CASE("the trim holds still outside its window and stays within its limit") {
  CommandTrim trim(TrimParams{10.0, 0.1, 0.05});
  trim.adapt(0.5, 0.1, 0.2);  // |angle| not below the window
  trim.adapt(0.5, -0.2, 0.2);
  CHECK(trim.rate_rad_s() == 0.0);
  for (int i = 0; i < 100; ++i) {
    trim.adapt(-0.5, 0.0, 0.2);
  }
  CHECK(trim.rate_rad_s() == 0.05);
  trim.adapt(0.01, std::numeric_limits<double>::quiet_NaN(), 0.2);  // no angle: no change
  CHECK(trim.rate_rad_s() == 0.05);
  trim.set_rate_rad_s(-3.0);
  CHECK(trim.rate_rad_s() == -0.05);
  CHECK_THROWS_WITH(trim.set_rate_rad_s(std::numeric_limits<double>::infinity()),
                    Catch::Contains("CommandTrim rate") && Catch::Contains("must be finite"));
}

TEST_CASE("trim parameters are validated naming the field") {
  CHECK_THROWS_WITH(CommandTrim(TrimParams{-1.0, 0.1, 0.5}),
                    Catch::Contains("TrimParams.gain") && Catch::Contains("-1"));
  CHECK_THROWS_WITH(CommandTrim(TrimParams{1.0, 0.0, 0.5}),
                    Catch::Contains("TrimParams.window_rad"));
  CHECK_THROWS_AS(CommandTrim(TrimParams{1.0, 0.1, std::numeric_limits<double>::quiet_NaN()}),
                  InvalidParameter);
}
