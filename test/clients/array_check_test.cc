// Checking the array configuration with the tool. `viwid calibrate
// --detect-layout` on a capture whose CSI rows are in another antenna order
// than the configuration says (WiROS's square order, configured as the
// default SQUARE_19MM): the tool names the right order beside the configured
// one's error and writes an array block that works. `viwid run`'s summary
// shows the turn self-check, for a right and a permuted layout.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "rotating_capture.h"
#include "tool_runner.h"
#include "viwid/csi/array_presets.h"
#include "viwid/io/config.h"
#include "viwid/io/recording.h"
#include "viwid/tool/convert.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

using testing::Viwid;

std::string SnippetText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A robot turning on the spot at the origin beside an AP 5 m along +x: the
// recording's CSI (rows in `wired` order), its ground truth and the AP file.
void WriteTurningCapture(const csi::ArrayGeometry& wired, const std::string& dir) {
  const auto capture = csi::testing::RotatingCapture(wired, 1500, 11);
  io::RecordingWriter w;
  std::string error;
  v1::RecordingHeader header;
  header.set_producer("calibrate_test");
  ASSERT_TRUE(w.Open(dir + "/cap.viwidrec", header, &error)) << error;
  Trajectory gt;
  for (const csi::CalibrationSample& s : capture) {
    v1::Envelope e;
    csi::CsiPacket packet = s.packet;
    packet.transmitter = "ap1";
    packet.rssi_dbm = -50.0;
    *e.mutable_csi() = CsiToProto(packet);
    ASSERT_TRUE(w.Append(e, &error)) << error;
    // The AP is at azimuth 0 in the world; seen at azimuth a from a body
    // with yaw -a.
    StampedPose p;
    p.t_ns = s.packet.t_ns;
    p.pose.linear() = Eigen::AngleAxisd(-s.true_azimuth_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    gt.push_back(p);
  }
  ASSERT_TRUE(w.Close(&error)) << error;
  WriteTum(dir + "/gt.tum", gt);
  std::ofstream(dir + "/aps.csv") << "ap_id,x,y,z\nap1,5,0,0\n";
}

TEST(CalibrateDetectLayout, FindsTheWirosOrderOfAPermutedCaptureAndWritesTheSnippet) {
  const std::string d = ::testing::TempDir() + "/detect_layout";
  ASSERT_EQ(std::system(("rm -rf " + d + " && mkdir -p " + d).c_str()), 0);
  WriteTurningCapture(csi::WirosSquare19mm(), d);
  std::ofstream(d + "/square.textproto") << "array { layout: SQUARE_19MM mount_z_m: 0 }\n";
  ::testing::internal::CaptureStdout();
  const int rc = Viwid({"calibrate", d + "/cap.viwidrec", "--detect-layout", "--config",
                        d + "/square.textproto", "--groundtruth", d + "/gt.tum", "--aps-truth",
                        d + "/aps.csv", "--output", d + "/array.textproto"});
  const std::string out = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("does NOT fit"), std::string::npos) << out;
  EXPECT_NE(out.find("(WIROS_SQUARE)"), std::string::npos) << out;
  EXPECT_EQ(out.find("does not tell them apart"), std::string::npos) << out;
  const std::string snippet = SnippetText(d + "/array.textproto");
  EXPECT_NE(snippet.find("layout: WIROS_SQUARE"), std::string::npos) << snippet;

  // The snippet is a working configuration: detection with it finds nothing to change.
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(Viwid({"calibrate", d + "/cap.viwidrec", "--detect-layout", "--config",
                   d + "/array.textproto", "--groundtruth", d + "/gt.tum", "--aps-truth",
                   d + "/aps.csv"}),
            0);
  const std::string again = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(again.find("the configured layout fits best"), std::string::npos) << again;
}

// `viwid run R --config C` on a simulated run with raw CSI of the 19 mm square:
// its summary's self-check line.
std::string RunSummary(const std::string& dir, const std::string& layout) {
  std::ofstream(dir + "/" + layout + ".textproto") << "array { layout: " << layout << " }\n";
  ::testing::internal::CaptureStdout();
  const int rc = Viwid({"run", dir + "/sim.viwidrec", "--config", dir + "/" + layout + ".textproto",
                        "--output", dir + "/est.tum"});
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0) << out;
  return out;
}

TEST(RunSelfCheck, TheSummaryTellsTheRightLayoutFromAPermutedOne) {
  const std::string d = ::testing::TempDir() + "/run_self_check";
  ASSERT_EQ(std::system(("rm -rf " + d + " && mkdir -p " + d).c_str()), 0);
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(Viwid({"simulate", "--output", d + "/sim.viwidrec", "--duration", "300", "--csi",
                   "--csi-bandwidth", "20"}),
            0);
  ::testing::internal::GetCapturedStdout();
  const std::string right = RunSummary(d, "SQUARE_19MM");
  EXPECT_NE(right.find("array self-check: consistent"), std::string::npos) << right;
  EXPECT_EQ(right.find("likely cause"), std::string::npos) << right;
  const std::string permuted = RunSummary(d, "WIROS_SQUARE");
  EXPECT_NE(permuted.find("array self-check: inconsistent"), std::string::npos) << permuted;
  EXPECT_NE(permuted.find("likely cause: bearings do not follow"), std::string::npos) << permuted;
}

TEST(CalibrateDetectLayout, ACaptureFromOneDirectionIsReportedAsNotTellingOrdersApart) {
  // A static capture: one true bearing (30 deg) for every packet.
  const std::string d = ::testing::TempDir() + "/detect_layout_static";
  ASSERT_EQ(std::system(("rm -rf " + d + " && mkdir -p " + d).c_str()), 0);
  const auto capture = csi::testing::RotatingCapture(csi::WirosSquare19mm(), 300, 12, 0.0);
  io::RecordingWriter w;
  std::string error;
  ASSERT_TRUE(w.Open(d + "/static.viwidrec", v1::RecordingHeader(), &error)) << error;
  for (const csi::CalibrationSample& s : capture) {
    csi::CsiPacket packet = s.packet;
    packet.rssi_dbm = -50.0;
    v1::Envelope e;
    *e.mutable_csi() = CsiToProto(packet);
    ASSERT_TRUE(w.Append(e, &error)) << error;
  }
  ASSERT_TRUE(w.Close(&error)) << error;
  ::testing::internal::CaptureStdout();
  const int rc = Viwid({"calibrate", d + "/static.viwidrec", "--detect-layout", "--bearing-rad", "0",
                        "--output", d + "/array.textproto"});
  const std::string out = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("does not tell them apart"), std::string::npos) << out;
  // Whatever it picked, the snippet is a configuration the daemon takes.
  v1::DaemonConfig config;
  ASSERT_TRUE(io::LoadDaemonConfig(d + "/array.textproto", &config, &error)) << error;
  EXPECT_TRUE(io::CheckDaemonConfig(config, &error)) << error;
}

TEST(CalibrateDetectLayout, NeedsKnownBearings) {
  EXPECT_EQ(Viwid({"calibrate", "x.viwidrec", "--detect-layout"}), 2);
}

}  // namespace
}  // namespace viwid::tool
