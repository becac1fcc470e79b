// Bearings CSV import: columns found by header name, the optional
// front_back_ambiguous column, malformed lines named by line number, unsorted rows.
#include "viwid/tool/bearings_csv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseBearingsCsv(text, "b.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(BearingsCsv, ParsesRowsAndWrapsAngles) {
  const auto rows = ParseBearingsCsv(
      "t,ap_id,bearing_rad,rssi_dbm\n"
      "1700000000.5,aa:bb:cc:dd:ee:01,0.25,-50\n"
      "# a comment\n"
      "1700000000.6, my-ap ,4.0,-61.5,extra-column-ignored\n",
      "b.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t_ns, INT64_C(1700000000500000000));
  EXPECT_EQ(rows[0].ap_id, "aa:bb:cc:dd:ee:01");
  EXPECT_DOUBLE_EQ(rows[0].azimuth_rad, 0.25);
  EXPECT_DOUBLE_EQ(rows[0].rssi_dbm, -50);
  EXPECT_EQ(rows[1].ap_id, "my-ap");  // fields are trimmed
  EXPECT_NEAR(rows[1].azimuth_rad, 4.0 - 2 * M_PI, 1e-12);
}

TEST(BearingsCsv, WrapsMinusPiToPi) {
  const auto rows =
      ParseBearingsCsv("t,ap_id,bearing_rad,rssi_dbm\n1,a,-3.141592653589793,-40\n", "x");
  EXPECT_GT(rows[0].azimuth_rad, 0);
}

TEST(BearingsCsv, MalformedLinesAreNamedByLineNumber) {
  EXPECT_EQ(ErrorOf("time,ap,b,r\n1,a,0,-50\n").rfind("b.csv:1: the header has no column 't'", 0),
            0u);
  EXPECT_EQ(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n1,a,0,-50\n2,a,0\n"),
            "b.csv:3: expected at least 4 fields (as the header's columns), got 3");
  EXPECT_NE(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n\n1,a,zero,-50\n").find("b.csv:3: bearing_rad"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n1,a,0,-500\n").find("b.csv:2: rssi_dbm"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n1,,0,-50\n").find("b.csv:2: ap_id"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\nx,a,0,-50\n").find("b.csv:2: time"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n1,a,180,-50\n").find("b.csv:2: bearing_rad 180"),
            std::string::npos);
  EXPECT_NE(ErrorOf("").find("no header"), std::string::npos);
}

TEST(BearingsCsv, ColumnsAreFoundByHeaderNameInAnyOrder) {
  const auto rows = ParseBearingsCsv(
      "rssi_dbm,bearing_rad,channel,front_back_ambiguous,ap_id,t\n"
      "-50,0.25,36,1,ap-1,12.5\n"
      "-61,-0.5,36,0,ap-2,13\n",
      "b.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t_ns, INT64_C(12500000000));
  EXPECT_EQ(rows[0].ap_id, "ap-1");
  EXPECT_DOUBLE_EQ(rows[0].azimuth_rad, 0.25);
  EXPECT_DOUBLE_EQ(rows[0].rssi_dbm, -50);
  EXPECT_TRUE(rows[0].front_back_ambiguous);
  EXPECT_EQ(rows[1].ap_id, "ap-2");
  EXPECT_DOUBLE_EQ(rows[1].azimuth_rad, -0.5);
  EXPECT_FALSE(rows[1].front_back_ambiguous);
  // Without the column nothing is ambiguous.
  EXPECT_FALSE(ParseBearingsCsv("t,ap_id,bearing_rad,rssi_dbm\n1,a,0,-50\n", "x")[0]
                   .front_back_ambiguous);
}

TEST(BearingsCsv, FrontBackAmbiguousIsZeroOrOneAndHeaderColumnsAreUnique) {
  const std::string header = "t,ap_id,bearing_rad,rssi_dbm,front_back_ambiguous\n";
  for (const char* bad : {"2", "true", "", "-1"}) {
    EXPECT_EQ(ErrorOf(header + "1,a,0,-50,1\n1,a,0,-50," + bad + "\n"),
              std::string("b.csv:3: front_back_ambiguous '") + bad + "' is not 0 or 1")
        << bad;
  }
  // A row must hold every column the header uses, the last one included.
  EXPECT_EQ(ErrorOf(header + "1,a,0,-50\n"),
            "b.csv:2: expected at least 5 fields (as the header's columns), got 4");
  EXPECT_EQ(ErrorOf("t,ap_id,t,bearing_rad,rssi_dbm\n1,a,1,0,-50\n"),
            "b.csv:1: column 't' is named twice in the header");
  EXPECT_EQ(ErrorOf("t,ap_id,bearing_rad,front_back_ambiguous\n1,a,0,1\n")
                .rfind("b.csv:1: the header has no column 'rssi_dbm'", 0),
            0u);
}

TEST(BearingsCsv, TimeZeroIsATimeAndNegativeTimesAreRefused) {
  const auto rows = ParseBearingsCsv("t,ap_id,bearing_rad,rssi_dbm\n0.0000,a,0,-50\n", "x");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].t_ns, 0);
  EXPECT_EQ(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n0,a,0,-50\n-0.5,a,0,-50\n"),
            "b.csv:3: time '-0.5' is negative: sensor times must be >= 0 (shift the log's clock "
            "to start at 0 or later)");
}

TEST(BearingsCsv, UnsortedRowsAreSortedAndReported) {
  BearingsReadReport rep;
  const auto rows = ParseBearingsCsv(
      "t,ap_id,bearing_rad,rssi_dbm\n3,a,0.3,-50\n1,b,0.1,-50\n2,a,0.2,-50\n", "x", &rep);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].ap_id, "b");
  EXPECT_DOUBLE_EQ(rows[1].azimuth_rad, 0.2);
  EXPECT_DOUBLE_EQ(rows[2].azimuth_rad, 0.3);
  EXPECT_EQ(rep.out_of_order, 1u);
  EXPECT_EQ(rep.first_out_of_order_line, 3);
}

}  // namespace
}  // namespace viwid::tool
