// The hardware presets: positions as the hardware's software lists them, and
// the done-when figure: CSI synthesized in WiROS's antenna order
// gives <= 3 deg median bearing error with the WiROS preset (and garbage
// with the default SQUARE_19MM, the trap the preset removes).
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "rotating_capture.h"
#include "test_util.h"
#include "viwid/csi/array_presets.h"
#include "viwid/csi/frontend.h"

namespace viwid::csi {
namespace {

using testing::Deg;

// Absolute bearing errors (degrees) of the frontend's bearings over a capture.
std::vector<double> CaptureErrorsDeg(const ArrayGeometry& configured,
                                     const std::vector<CalibrationSample>& capture) {
  Frontend f(testing::CaptureOptions(), configured);
  std::vector<double> errors;
  size_t i = 0;
  for (const CalibrationSample& s : capture) {
    const AddResult r = f.AddPacket(s.packet);
    EXPECT_EQ(r.result, PacketResult::kAccepted);
    if (r.bearing) {
      // Truth of the packet nearest to the bearing's time (the window centre).
      while (i + 1 < capture.size() &&
             std::llabs(capture[i + 1].packet.t_ns - r.bearing->t_ns) <=
                 std::llabs(capture[i].packet.t_ns - r.bearing->t_ns)) {
        ++i;
      }
      errors.push_back(Deg(std::abs(WrapAngle(r.bearing->azimuth_rad - capture[i].true_azimuth_rad))));
    }
  }
  return errors;
}

double MedianDeg(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 180.0 : v[v.size() / 2];
}

TEST(ArrayPresets, WirosSquareIsWirosOrderRecentred) {
  const ArrayGeometry g = WirosSquare19mm();
  ASSERT_EQ(g.num_antennas(), 4);
  const double h = 0.0095;
  EXPECT_TRUE(g.positions()[0].isApprox(Eigen::Vector2d(h, -h)));
  EXPECT_TRUE(g.positions()[1].isApprox(Eigen::Vector2d(h, h)));
  EXPECT_TRUE(g.positions()[2].isApprox(Eigen::Vector2d(-h, -h)));
  EXPECT_TRUE(g.positions()[3].isApprox(Eigen::Vector2d(-h, h)));
  EXPECT_FALSE(g.front_back_ambiguous());
}

TEST(ArrayPresets, WirosLinearArraysAreAlongYInPortOrderOrInSequence) {
  const ArrayGeometry port = WirosLinear26mm();
  const ArrayGeometry seq = WirosLinear26mmSequential();
  const double y_port[] = {-0.039, 0.013, -0.013, 0.039};
  const double y_seq[] = {-0.039, -0.013, 0.013, 0.039};
  for (int m = 0; m < 4; ++m) {
    EXPECT_NEAR(port.positions()[m].x(), 0.0, 1e-12);
    EXPECT_NEAR(port.positions()[m].y(), y_port[m], 1e-12) << m;
    EXPECT_NEAR(seq.positions()[m].y(), y_seq[m], 1e-12) << m;
  }
  EXPECT_TRUE(port.front_back_ambiguous());
  // Broadside +x, as the LINEAR preset and WiROS's "forward axis".
  EXPECT_NEAR(port.search_center_rad(), 0.0, 1e-12);
  // The sequential wiring is the LINEAR preset at 26 mm.
  const ArrayGeometry ula = ArrayGeometry::UniformLinear(4, 0.026);
  for (int m = 0; m < 4; ++m) EXPECT_TRUE(seq.positions()[m].isApprox(ula.positions()[m]));
}

TEST(ArrayPresets, WirosOrderCsiWithinThreeDegreesMedianWithThePreset) {
  // The capture: 80 MHz, 234 tones, 2000 packets, WiROS's order.
  const auto capture = testing::RotatingCapture(WirosSquare19mm(), 2000, 17);
  ASSERT_EQ(capture.front().packet.subcarriers.size(), 234u);
  const std::vector<double> preset = CaptureErrorsDeg(WirosSquare19mm(), capture);
  const std::vector<double> wrong = CaptureErrorsDeg(ArrayGeometry::Square19mm(), capture);
  ASSERT_GE(preset.size(), 150u);  // ~10 bearings/s over 20 s
  const double preset_median = MedianDeg(preset), wrong_median = MedianDeg(wrong);
  std::printf("WiROS-order CSI: preset median %.2f deg, SQUARE_19MM median %.1f deg (%zu bearings)\n",
              preset_median, wrong_median, preset.size());
  EXPECT_LE(preset_median, 3.0);
  EXPECT_GT(wrong_median, 30.0);
}

}  // namespace
}  // namespace viwid::csi
