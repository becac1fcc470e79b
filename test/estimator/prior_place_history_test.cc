// PriorPlaceHistory: repeated places of an AP's prior bearings inflate σ by
// √(1 + k); other places, old entries and the off switch do not.
#include "viwid/estimator/prior_place_history.h"

#include <gtest/gtest.h>

#include <cmath>

namespace viwid::est {
namespace {

constexpr int64_t kSecond = 1000000000;

TEST(PriorPlaceHistory, StandingStillInflatesBySquareRootOfTheCount) {
  PriorPlaceHistory h;
  const PriorPlaceOptions o;  // the defaults: 0.25 m, 30 s
  for (int k = 0; k < 20; ++k) {
    const double f = h.InflationAndRecord({2.0, 3.0}, k * kSecond / 2, o);
    EXPECT_DOUBLE_EQ(f, std::sqrt(1.0 + k)) << k;
  }
}

TEST(PriorPlaceHistory, DrivingOnCountsOnlyPlacesWithinTheRadius) {
  PriorPlaceHistory h;
  PriorPlaceOptions o;
  o.radius_m = 1.0;
  // 0.6 m apart: each place has only its predecessor within 1 m.
  EXPECT_DOUBLE_EQ(h.InflationAndRecord({0.0, 0.0}, 0, o), 1.0);
  for (int k = 1; k < 10; ++k)
    EXPECT_DOUBLE_EQ(h.InflationAndRecord({0.6 * k, 0.0}, k * kSecond, o), std::sqrt(2.0)) << k;
  // With the default radius (0.25 m, below the keyframes' 0.3 m spacing) a
  // robot driving on at keyframe spacing is not inflated at all.
  PriorPlaceHistory g;
  const PriorPlaceOptions d;
  for (int k = 0; k < 10; ++k)
    EXPECT_DOUBLE_EQ(g.InflationAndRecord({0.3 * k, 0.0}, k * kSecond, d), 1.0) << k;
  // A place 5 m from all of them.
  EXPECT_DOUBLE_EQ(h.InflationAndRecord({0.0, 5.0}, 10 * kSecond, o), 1.0);
}

TEST(PriorPlaceHistory, ForgetsAfterTheMemory) {
  PriorPlaceHistory h;
  const PriorPlaceOptions o;
  for (int k = 0; k < 5; ++k) h.InflationAndRecord({1.0, 1.0}, k * kSecond, o);
  // 31 s after the last one: all five are older than 30 s.
  EXPECT_DOUBLE_EQ(h.InflationAndRecord({1.0, 1.0}, 35 * kSecond, o), 1.0);
  EXPECT_EQ(h.size(), 1u);
}

TEST(PriorPlaceHistory, StaysBoundedWhenKeyframesComeFast) {
  PriorPlaceHistory h;
  PriorPlaceOptions o;
  o.max_entries = 16;
  for (int k = 0; k < 100; ++k) h.InflationAndRecord({0.0, 0.0}, k * kSecond / 100, o);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_DOUBLE_EQ(h.InflationAndRecord({0.0, 0.0}, kSecond, o), std::sqrt(17.0));
}

TEST(PriorPlaceHistory, OffRecordsNothing) {
  PriorPlaceHistory h;
  PriorPlaceOptions o;
  o.radius_m = 0.0;
  for (int k = 0; k < 10; ++k) EXPECT_DOUBLE_EQ(h.InflationAndRecord({0.0, 0.0}, k, o), 1.0);
  EXPECT_EQ(h.size(), 0u);
}

}  // namespace
}  // namespace viwid::est
