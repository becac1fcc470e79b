// `viwid simulate`: deterministic for a seed, and the bearing errors in the
// files it writes have the requested statistics (median and 90th percentile
// within 10%).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tool_runner.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"
#include "viwid/tool/ap_map_io.h"
#include "viwid/tool/eval.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

using testing::Viwid;

std::string TempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/viwid_sim_" + name;
  std::string cmd = "rm -rf '" + d + "' && mkdir -p '" + d + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return d;
}

std::vector<std::string> SerializedRecords(const std::string& path) {
  v1::RecordingHeader header;
  std::vector<v1::Envelope> envelopes;
  io::RecordingError error;
  EXPECT_TRUE(io::ReadRecording(path, &header, &envelopes, &error)) << error.message;
  std::vector<std::string> out;
  for (const v1::Envelope& e : envelopes) out.push_back(e.SerializeAsString());
  return out;
}

double Wrap(double a) {
  double w = std::remainder(a, 2 * M_PI);
  return w <= -M_PI ? w + 2 * M_PI : w;
}

// |reported − true| in degrees for every bearing of the recording, the truth
// computed from the written ground truth and AP files (square array, mounted
// without rotation: the azimuth in the array frame is the body-frame one).
std::vector<double> BearingErrorsDeg(const std::string& stem) {
  const Trajectory gt = ReadTum(stem + ".groundtruth.tum");
  std::map<std::string, Eigen::Vector3d> aps;
  for (const ApPosition& a : ReadApCsv(stem + ".aps.csv")) aps[a.id] = a.position;
  v1::RecordingHeader header;
  std::vector<v1::Envelope> envelopes;
  io::RecordingError error;
  EXPECT_TRUE(io::ReadRecording(stem + ".viwidrec", &header, &envelopes, &error));
  std::vector<double> out;
  for (const v1::Envelope& e : envelopes) {
    if (!e.has_bearing()) continue;
    Eigen::Isometry3d body;
    if (!InterpolatePose(gt, e.bearing().timestamp_ns(), 0.5, &body)) continue;
    const Eigen::Vector3d d = body.inverse() * aps.at(e.bearing().ap_mac());
    const double truth = std::atan2(d.y(), d.x());
    out.push_back(std::abs(Wrap(e.bearing().azimuth_rad() - truth)) * 180 / M_PI);
  }
  return out;
}

TEST(Simulate, DeterministicForASeed) {
  const std::string a = TempDir("a"), b = TempDir("b"), c = TempDir("c");
  for (const std::string& d : {a, b}) {
    ASSERT_EQ(Viwid({"simulate", "--output", d + "/r.viwidrec", "--duration", "90", "--seed", "3"}),
              0);
  }
  ASSERT_EQ(Viwid({"simulate", "--output", c + "/r.viwidrec", "--duration", "90", "--seed", "4"}),
            0);
  const auto ra = SerializedRecords(a + "/r.viwidrec");
  ASSERT_GT(ra.size(), 1000u);
  EXPECT_EQ(ra, SerializedRecords(b + "/r.viwidrec"));
  EXPECT_NE(ra, SerializedRecords(c + "/r.viwidrec"));
  for (const char* f : {"/r.groundtruth.tum", "/r.odometry.tum", "/r.aps.csv"}) {
    EXPECT_EQ(ReadFileText(a + f), ReadFileText(b + f)) << f;
  }
  EXPECT_NE(ReadFileText(a + "/r.odometry.tum"), ReadFileText(c + "/r.odometry.tum"));
}

TEST(Simulate, BearingErrorsHaveTheRequestedStatistics) {
  const std::string d = TempDir("stats");
  struct Target {
    double median, p90;
  };
  for (const Target t : {Target{5.0, 25.0}, Target{10.0, 45.0}}) {
    ASSERT_EQ(Viwid({"simulate", "--output", d + "/r.viwidrec", "--duration", "600",
                     "--bearing-median-deg", std::to_string(t.median), "--bearing-p90-deg",
                     std::to_string(t.p90)}),
              0);
    std::vector<double> e = BearingErrorsDeg(d + "/r");
    ASSERT_GT(e.size(), 3000u);
    std::sort(e.begin(), e.end());
    EXPECT_NEAR(Percentile(e, 50), t.median, 0.1 * t.median);
    EXPECT_NEAR(Percentile(e, 90), t.p90, 0.1 * t.p90);
  }
}

TEST(Simulate, DefaultBearingErrorsAreThoseOfDesignSection6) {
  // Median 7–8°, 90th percentile 32–42° (real WiFi bearings, DESIGN §6).
  const std::string d = TempDir("default");
  ASSERT_EQ(Viwid({"simulate", "--output", d + "/r.viwidrec", "--duration", "600"}), 0);
  std::vector<double> e = BearingErrorsDeg(d + "/r");
  std::sort(e.begin(), e.end());
  EXPECT_NEAR(Percentile(e, 50), 7.5, 0.75);
  EXPECT_NEAR(Percentile(e, 90), 37.0, 3.7);
}

TEST(Simulate, RawCsiModeWritesValidPacketsInTimeOrder) {
  const std::string d = TempDir("csi");
  ASSERT_EQ(Viwid({"simulate", "--output", d + "/r.viwidrec", "--duration", "20", "--csi",
                   "--csi-rate", "20", "--csi-bandwidth", "20"}),
            0);
  v1::RecordingHeader header;
  std::vector<v1::Envelope> envelopes;
  io::RecordingError error;
  ASSERT_TRUE(io::ReadRecording(d + "/r.viwidrec", &header, &envelopes, &error));
  EXPECT_EQ(header.metadata().at("mode"), "csi");
  size_t csi = 0, odometry = 0;
  int64_t last = 0;
  for (const v1::Envelope& e : envelopes) {
    EXPECT_TRUE(io::ValidateEnvelope(e).ok());
    const int64_t t = e.has_csi() ? e.csi().timestamp_ns() : e.odometry().timestamp_ns();
    EXPECT_GE(t, last);
    last = t;
    if (e.has_csi()) {
      ++csi;
      EXPECT_EQ(e.csi().num_rx(), 4u);
      EXPECT_EQ(e.csi().subcarrier_table(), v1::SUBCARRIER_TABLE_VHT20_DATA);
      EXPECT_EQ(e.csi().csi_size(), 2 * 52 * 4);
    } else {
      ++odometry;
    }
  }
  EXPECT_EQ(odometry, 401u);           // 20 s at 20 Hz, both ends
  EXPECT_GT(csi, 4u * 20u * 20u / 2);  // 4 APs x 20 Hz x 20 s, less those under sensitivity
}

TEST(Simulate, BadOptionsAreUsageErrors) {
  EXPECT_EQ(Viwid({"simulate"}), 2);
  EXPECT_EQ(Viwid({"simulate", "--output", "/tmp/x", "--odometry", "magic"}), 2);
  EXPECT_EQ(Viwid({"simulate", "--output", "/tmp/x", "--bearing-median-deg", "5"}), 2);
  EXPECT_EQ(Viwid({"simulate", "--output", "/tmp/x", "--floor", "20by25"}), 2);
}

}  // namespace
}  // namespace viwid::tool
