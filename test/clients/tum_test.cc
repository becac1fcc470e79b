// TUM trajectory files: round trip, malformed lines named by line number,
// unsorted and repeated timestamps.
#include "viwid/tool/tum.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseTum(text, "odom.tum");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Tum, ParsesSecondsExactly) {
  int64_t t = 0;
  ASSERT_TRUE(ParseSecondsToNs("1700000000.123456789", &t));
  EXPECT_EQ(t, INT64_C(1700000000123456789));
  ASSERT_TRUE(ParseSecondsToNs("12", &t));
  EXPECT_EQ(t, INT64_C(12000000000));
  ASSERT_TRUE(ParseSecondsToNs("0.5", &t));
  EXPECT_EQ(t, INT64_C(500000000));
  ASSERT_TRUE(ParseSecondsToNs("1.0000000005", &t));  // rounds the 10th decimal
  EXPECT_EQ(t, INT64_C(1000000001));
  ASSERT_TRUE(ParseSecondsToNs("1.7e9", &t));
  EXPECT_EQ(t, INT64_C(1700000000000000000));
  EXPECT_FALSE(ParseSecondsToNs("-1", &t));
  EXPECT_FALSE(ParseSecondsToNs("abc", &t));
  EXPECT_FALSE(ParseSecondsToNs("1.2.3", &t));
  EXPECT_FALSE(ParseSecondsToNs("", &t));
  EXPECT_EQ(FormatNsAsSeconds(INT64_C(1700000000000000001)), "1700000000.000000001");
}

TEST(Tum, RoundTripIsLossless) {
  Trajectory in;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.t_ns = INT64_C(1700000000000000000) + i * INT64_C(10000001);
    p.pose.translation() = Eigen::Vector3d(0.1 * i, -0.37 * i, 0.001 * i);
    p.pose.linear() =
        Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
    in.push_back(p);
  }
  const std::string path = ::testing::TempDir() + "/roundtrip.tum";
  WriteTum(path, in);
  TumReadReport rep;
  const Trajectory out = ReadTum(path, &rep);
  ASSERT_EQ(out.size(), in.size());
  EXPECT_EQ(rep.out_of_order, 0u);
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].t_ns, in[i].t_ns);
    EXPECT_LT((out[i].pose.translation() - in[i].pose.translation()).norm(), 1e-7);
    EXPECT_LT((out[i].pose.linear() - in[i].pose.linear()).norm(), 1e-7);
  }
  // Writing what was read gives the same text: a fixed point.
  EXPECT_EQ(FormatTum(out), FormatTum(ReadTum(path)));
  std::remove(path.c_str());
}

TEST(Tum, AcceptsCommentsBlankLinesAndNearlyUnitQuaternions) {
  const Trajectory t = ParseTum(
      "# timestamp tx ty tz qx qy qz qw\n\n"
      "1.0 1 2 3 0 0 0 1.001\n"
      "2.0 1 2 3 0 0 0.7071068 0.7071068  # trailing comment\r\n",
      "x");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[1].pose.linear()(1, 0), 1.0, 1e-6);  // 90° about z
  EXPECT_DOUBLE_EQ(t[0].pose.translation().z(), 3.0);
}

TEST(Tum, MalformedLinesAreNamedByLineNumber) {
  EXPECT_EQ(ErrorOf("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"),
            "odom.tum:2: expected 8 fields 't x y z qx qy qz qw', got 7");
  EXPECT_NE(ErrorOf("# c\n1 0 0 0 0 0 0 1\n\n2 0 nan 0 0 0 0 1\n").find("odom.tum:4: field 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf("x 0 0 0 0 0 0 1\n").find("odom.tum:1: time 'x'"), std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 2\n").find("odom.tum:2: quaternion norm"),
            std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 0\n").find("odom.tum:1:"), std::string::npos);
}

TEST(Tum, UnsortedTimestampsAreSortedAndReported) {
  TumReadReport rep;
  const Trajectory t = ParseTum(
      "1 0 0 0 0 0 0 1\n"
      "3 3 0 0 0 0 0 1\n"
      "2 2 0 0 0 0 0 1\n"
      "4 4 0 0 0 0 0 1\n"
      "4 9 0 0 0 0 0 1\n",  // repeated time: the first is kept
      "x", &rep);
  ASSERT_EQ(t.size(), 4u);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(t[i].t_ns, static_cast<int64_t>(i + 1) * 1000000000);
    EXPECT_DOUBLE_EQ(t[i].pose.translation().x(), i == 0 ? 0.0 : static_cast<double>(i + 1));
  }
  EXPECT_EQ(rep.out_of_order, 1u);
  EXPECT_EQ(rep.first_out_of_order_line, 3);
  EXPECT_EQ(rep.duplicate_times, 1u);
  EXPECT_EQ(rep.poses, 4u);
}

TEST(Tum, MissingFileIsAnError) { EXPECT_THROW(ReadTum("/nonexistent/dir/x.tum"), InputError); }

}  // namespace
}  // namespace viwid::tool
