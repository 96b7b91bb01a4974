// Tests for armxfer/io/csv.hpp: formatting, the column-count check, exact round trips, and
// read_csv's refusals.
#include <armxfer/io/csv.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "io_test_support.hpp"
#include "temp_dir.hpp"

using armxfer::CsvWriter;
using io_test::format_error_of;
using Catch::Matchers::Contains;

TEST_CASE("csv: cells are formatted exactly and quoted when needed", "[csv]") {
  CsvWriter csv({"step", "return", "note"});
  csv.row(1000, 0.1, "plain");
  csv.row(2, 1.0 / 3.0, "a,b");
  csv.row(-3, 0.1f, "say \"hi\"");
  csv.row(std::uint64_t{18446744073709551615ull}, std::numeric_limits<double>::quiet_NaN(), " padded");
  csv.row(true, std::numeric_limits<double>::infinity(), "two\nlines");
  csv.row(false, -std::numeric_limits<double>::infinity(), std::string("std::string"));
  csv.row(0, 1e-300, "");
  CHECK(csv.row_count() == 7);
  CHECK(csv.str() ==
        "step,return,note\n"
        "1000,0.1,plain\n"
        "2,0.3333333333333333,\"a,b\"\n"
        "-3,0.1,\"say \"\"hi\"\"\"\n"
        "18446744073709551615,nan,\" padded\"\n"
        "1,inf,\"two\nlines\"\n"
        "0,-inf,std::string\n"
        "0,1e-300,\n");
  CsvWriter quoted({"a,b", "c"});
  CHECK(quoted.str() == "\"a,b\",c\n");
}

TEST_CASE("csv: rows from ranges", "[csv]") {
  CsvWriter csv({"x", "y", "z"});
  csv.row(std::vector<double>{1.5, 2.5, 3.5});
  const std::array<float, 3> f{0.1f, 0.2f, 0.3f};
  csv.row(std::span<const float>(f));
  csv.row(std::array<int, 3>{7, 8, 9});
  csv.row({4.0, 5.0, 6.0});
  CHECK(csv.str() == "x,y,z\n1.5,2.5,3.5\n0.1,0.2,0.3\n7,8,9\n4,5,6\n");
}

TEST_CASE("csv: the value count must match the header", "[csv]") {
  CsvWriter csv({"step", "return", "success"});
  csv.row(1, 2, 3);
  CHECK_THROWS_WITH(csv.row(1, 2), Contains("row 2 has 2 values, the header has 3 columns"));
  CHECK_THROWS_WITH(csv.row(std::vector<double>{1, 2, 3, 4}), Contains("has 4 values, the header has 3 columns"));
  CHECK_THROWS_AS(csv.row({1.0}), std::invalid_argument);
  CHECK(csv.row_count() == 1);
  CHECK(csv.str() == "step,return,success\n1,2,3\n");  // a refused row writes nothing
  CHECK_THROWS_WITH(CsvWriter({"a", "b", "a"}), Contains("column \"a\" appears twice"));
  CHECK_THROWS_AS(CsvWriter(std::vector<std::string>{}), std::invalid_argument);
}

TEST_CASE("csv: save and read_csv round trip exactly", "[csv]") {
  io_test::TempDir dir;
  const std::vector<double> values = {1.0 / 3.0,
                                      0.1,
                                      -0.0,
                                      1e-300,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::quiet_NaN(),
                                      std::nextafter(1.0, 2.0)};
  CsvWriter csv({"i", "value", "odd \"name\", here"});
  for (std::size_t i = 0; i < values.size(); ++i) csv.row(static_cast<int>(i), values[i], values[i] * 2);
  const auto path = dir / "curve.csv";
  csv.save(path);
  CHECK(dir.entries() == std::vector<std::string>{"curve.csv"});
  CHECK(armxfer::read_text_file(path) == csv.str());

  const armxfer::CsvTable t = armxfer::read_csv(path);
  CHECK(t.header == std::vector<std::string>{"i", "value", "odd \"name\", here"});
  REQUIRE(t.rows.size() == values.size());
  const auto col = t.column("value");
  for (std::size_t i = 0; i < values.size(); ++i) {
    CAPTURE(i);
    CHECK(t.rows[i][0] == static_cast<double>(i));
    if (std::isnan(values[i])) {
      CHECK(std::isnan(col[i]));
    } else {
      CHECK(col[i] == values[i]);
      CHECK(std::signbit(col[i]) == std::signbit(values[i]));
    }
  }
  CHECK(t.column_index("odd \"name\", here") == 2);
  CHECK_THROWS_WITH(t.column("nope"), Contains("no column \"nope\"") && Contains("columns: i, value"));
}

TEST_CASE("csv: parse_csv accepts CRLF, blank lines, spaces and empty cells", "[csv]") {
  const auto t = armxfer::parse_csv("a,\"b\"\r\n1, 2 \r\n\r\n3,\n");
  CHECK(t.header == std::vector<std::string>{"a", "b"});
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0] == std::vector<double>{1, 2});
  CHECK(t.rows[1][0] == 3);
  CHECK(std::isnan(t.rows[1][1]));
  CHECK(armxfer::parse_csv("only,header").rows.empty());
}

TEST_CASE("csv: read_csv refusals name the line and column", "[csv]") {
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("a,b\n1,2\n3,abc\n", "c.csv"); }),
             Contains("c.csv:3: column \"b\": \"abc\" is not a number"));
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("a,b\n1,2x\n", "c.csv"); }),
             Contains("c.csv:2: column \"b\": \"2x\" is not a number"));
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("a,b\n1,2,3\n", "c.csv"); }),
             Contains("c.csv:2: row has 3 cells, the header has 2 columns"));
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("a,b\n\"1,2\n", "c.csv"); }),
             Contains("c.csv:2: unterminated quoted CSV cell"));
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("", "c.csv"); }), Contains("empty CSV"));
  CHECK_THAT(format_error_of([] { (void)armxfer::parse_csv("a\n1e999\n", "c.csv"); }), Contains("out of range"));
  io_test::TempDir dir;
  CHECK_THROWS_AS(armxfer::read_csv(dir / "absent.csv"), armxfer::IoError);
}
