// Bearings CSV import: header, malformed lines named by line number, unsorted rows.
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
  EXPECT_EQ(ErrorOf("time,ap,b,r\n1,a,0,-50\n"),
            "b.csv:1: expected the header 't,ap_id,bearing_rad,rssi_dbm'");
  EXPECT_EQ(ErrorOf("t,ap_id,bearing_rad,rssi_dbm\n1,a,0,-50\n2,a,0\n"),
            "b.csv:3: expected 4 fields 't,ap_id,bearing_rad,rssi_dbm', got 3");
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
