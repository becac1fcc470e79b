#include "viwid/csi/subcarriers.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace viwid::csi {
namespace {

bool Contains(const std::vector<int>& v, int k) { return std::find(v.begin(), v.end(), k) != v.end(); }

TEST(Subcarriers, DataToneCounts) {
  EXPECT_EQ(DataSubcarriers(Bandwidth::k20MHz).size(), 52u);
  EXPECT_EQ(DataSubcarriers(Bandwidth::k40MHz).size(), 108u);
  EXPECT_EQ(DataSubcarriers(Bandwidth::k80MHz).size(), 234u);
  EXPECT_TRUE(DataSubcarriers(Bandwidth::kUnknown).empty());
}

TEST(Subcarriers, TablesAscendingSymmetricWithoutPilotsAndDc) {
  struct Case {
    Bandwidth bw;
    int edge;
    std::vector<int> excluded;
  };
  const Case cases[] = {
      {Bandwidth::k20MHz, 28, {0, 7, -7, 21, -21}},
      {Bandwidth::k40MHz, 58, {0, 1, -1, 11, -11, 25, -25, 53, -53}},
      {Bandwidth::k80MHz, 122, {0, 1, -1, 11, -11, 39, -39, 75, -75, 103, -103}},
  };
  for (const Case& c : cases) {
    const std::vector<int>& t = DataSubcarriers(c.bw);
    EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
    EXPECT_EQ(t.front(), -c.edge);
    EXPECT_EQ(t.back(), c.edge);
    for (int k : t) EXPECT_TRUE(Contains(t, -k)) << k;
    for (int k : c.excluded) EXPECT_FALSE(Contains(t, k)) << k;
  }
}

TEST(Subcarriers, FullFftBins) {
  EXPECT_EQ(FullFftSubcarriers(Bandwidth::k80MHz).size(), 256u);
  EXPECT_EQ(FullFftSubcarriers(Bandwidth::k80MHz).front(), -128);
  EXPECT_EQ(FullFftSubcarriers(Bandwidth::k80MHz).back(), 127);
  EXPECT_EQ(FftSize(Bandwidth::k40MHz), 128);
  EXPECT_EQ(BandwidthMhz(Bandwidth::k20MHz), 20);
  EXPECT_EQ(BandwidthMhz(Bandwidth::k80MHz), 80);
}

TEST(Subcarriers, ChannelFrequencies) {
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(1), 2412e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(6), 2437e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(13), 2472e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(14), 2484e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(36), 5180e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(42), 5210e6);
  EXPECT_DOUBLE_EQ(*ChannelCenterFrequencyHz(155), 5775e6);
  for (int bad : {0, -1, 15, 31, 178, 1000}) EXPECT_FALSE(ChannelCenterFrequencyHz(bad)) << bad;
}

TEST(Subcarriers, NexmonFlipIsTheLowest20MHzSubband) {
  int flipped = 0;
  for (int k : FullFftSubcarriers(Bandwidth::k80MHz)) {
    if (IsNexmonFlippedSubcarrier(Bandwidth::k80MHz, k)) {
      ++flipped;
      EXPECT_LE(k, -65);
    }
  }
  EXPECT_EQ(flipped, 64);  // raw bins 0..63
  EXPECT_FALSE(IsNexmonFlippedSubcarrier(Bandwidth::k40MHz, -60));
  EXPECT_FALSE(IsNexmonFlippedSubcarrier(Bandwidth::k80MHz, -64));
}

}  // namespace
}  // namespace viwid::csi
