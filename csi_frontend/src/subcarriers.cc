#include "viwid/csi/subcarriers.h"

#include <algorithm>
#include <cstdlib>

namespace viwid::csi {
namespace {

// Tones -edge..edge without the DC tones |k| <= dc and the pilots.
std::vector<int> MakeTable(int edge, int dc, std::vector<int> pilots) {
  std::vector<int> t;
  for (int k = -edge; k <= edge; ++k) {
    if (std::abs(k) <= dc) continue;
    if (std::find(pilots.begin(), pilots.end(), std::abs(k)) != pilots.end()) continue;
    t.push_back(k);
  }
  return t;
}

std::vector<int> MakeFull(int n) {
  std::vector<int> t;
  for (int k = -n / 2; k < n / 2; ++k) t.push_back(k);
  return t;
}

}  // namespace

int FftSize(Bandwidth bw) {
  switch (bw) {
    case Bandwidth::k20MHz: return 64;
    case Bandwidth::k40MHz: return 128;
    case Bandwidth::k80MHz: return 256;
    case Bandwidth::kUnknown: break;
  }
  return 0;
}

int BandwidthMhz(Bandwidth bw) { return FftSize(bw) * 5 / 16; }

namespace {

const std::vector<int>& ByBandwidth(Bandwidth bw, const std::vector<int>& k20,
                                    const std::vector<int>& k40, const std::vector<int>& k80) {
  static const std::vector<int> none;
  switch (bw) {
    case Bandwidth::k20MHz: return k20;
    case Bandwidth::k40MHz: return k40;
    case Bandwidth::k80MHz: return k80;
    case Bandwidth::kUnknown: break;
  }
  return none;
}

}  // namespace

const std::vector<int>& DataSubcarriers(Bandwidth bw) {
  static const std::vector<int> k20 = MakeTable(28, 0, {7, 21});
  static const std::vector<int> k40 = MakeTable(58, 1, {11, 25, 53});
  static const std::vector<int> k80 = MakeTable(122, 1, {11, 39, 75, 103});
  return ByBandwidth(bw, k20, k40, k80);
}

const std::vector<int>& FullFftSubcarriers(Bandwidth bw) {
  static const std::vector<int> k20 = MakeFull(64);
  static const std::vector<int> k40 = MakeFull(128);
  static const std::vector<int> k80 = MakeFull(256);
  return ByBandwidth(bw, k20, k40, k80);
}

std::optional<double> ChannelCenterFrequencyHz(int channel) {
  if (channel >= 1 && channel <= 13) return (2407.0 + 5.0 * channel) * 1e6;
  if (channel == 14) return 2484.0e6;
  if (channel >= 32 && channel <= 177) return (5000.0 + 5.0 * channel) * 1e6;
  return std::nullopt;
}

bool IsNexmonFlippedSubcarrier(Bandwidth bw, int k) {
  return bw == Bandwidth::k80MHz && k < -64;
}

}  // namespace viwid::csi
