// DetectLayout on captures whose CSI rows are in another order than the
// configuration says: the true order wins, beside the configured one's error.
#include <gtest/gtest.h>

#include "rotating_capture.h"
#include "test_util.h"
#include "viwid/csi/array_presets.h"
#include "viwid/csi/layout_detect.h"

namespace viwid::csi {
namespace {

using testing::Deg;

bool SameGeometry(const std::vector<Eigen::Vector2d>& a, const ArrayGeometry& b) {
  for (int m = 0; m < b.num_antennas(); ++m) {
    if ((a[m] - b.positions()[m]).norm() > 1e-9) return false;
  }
  return true;
}

TEST(LayoutDetect, FindsWirosOrderWhenSquare19mmIsConfigured) {
  const auto capture = testing::RotatingCapture(WirosSquare19mm(), 1000, 5);
  const LayoutDetection d =
      DetectLayout(ArrayGeometry::Square19mm(), capture, testing::CaptureOptions());
  ASSERT_TRUE(d.error.empty()) << d.error;
  // The square's symmetries: 48 (order, mirror) pairs make 24 geometries.
  EXPECT_EQ(d.ranked.size(), 24u);
  ASSERT_FALSE(d.ranked.empty());
  const LayoutCandidate& best = d.ranked.front();
  EXPECT_TRUE(SameGeometry(best.positions, WirosSquare19mm()));
  EXPECT_LE(Deg(best.median_error_rad), 3.0);
  EXPECT_GT(Deg(d.configured.median_error_rad), 30.0);
  EXPECT_TRUE(d.configured.identity());
  EXPECT_GT(best.bearings, 50);
}

TEST(LayoutDetect, TheRightConfigurationRanksFirst) {
  const auto capture = testing::RotatingCapture(ArrayGeometry::Square19mm(), 1000, 6);
  const LayoutDetection d =
      DetectLayout(ArrayGeometry::Square19mm(), capture, testing::CaptureOptions());
  ASSERT_FALSE(d.ranked.empty());
  EXPECT_TRUE(d.ranked.front().identity());
  EXPECT_LE(Deg(d.ranked.front().median_error_rad), 3.0);
}

TEST(LayoutDetect, FindsASwappedLinearWiring) {
  // Wired in sequence, configured in the AC86U port order: the middle
  // antennas swapped. Bearings sweep 0..160 deg (front/back folded).
  const auto capture =
      testing::RotatingCapture(WirosLinear26mmSequential(), 1000, 7, testing::Rad(160.0));
  const LayoutDetection d =
      DetectLayout(WirosLinear26mm(), capture, testing::CaptureOptions());
  ASSERT_FALSE(d.ranked.empty());
  EXPECT_TRUE(SameGeometry(d.ranked.front().positions, WirosLinear26mmSequential()));
  EXPECT_LE(Deg(d.ranked.front().median_error_rad), 3.0);
  EXPECT_GT(Deg(d.configured.median_error_rad), 2.0 * Deg(d.ranked.front().median_error_rad));
}

TEST(LayoutDetect, RefusesTooManyAntennasAndEmptyCaptures) {
  EXPECT_FALSE(DetectLayout(ArrayGeometry::UniformLinear(8, 0.02), {}, testing::CaptureOptions())
                   .error.empty());
  EXPECT_FALSE(DetectLayout(ArrayGeometry::Square19mm(), {}, testing::CaptureOptions()).error.empty());
}

}  // namespace
}  // namespace viwid::csi
