#include "viwid/tool/nexmon_frame.h"

#include <cmath>
#include <cstdio>

namespace viwid::tool {
namespace {

uint16_t LoadLe16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

uint32_t LoadLe32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

// One packed floating-point word (nexmon's unpack_float without its
// autoscale: every word keeps its own exponent, so the cores of one packet
// keep their relative gains). M counts the sign bit of each part.
std::complex<float> UnpackFloatWord(uint32_t w, int mantissa_bits, int exponent_bits) {
  const uint32_t mantissa_mask = (1u << (mantissa_bits - 1)) - 1u;
  const uint32_t exponent_mask = (1u << exponent_bits) - 1u;
  int exponent = static_cast<int>(w & exponent_mask);
  if (exponent >= (1 << (exponent_bits - 1))) exponent -= 1 << exponent_bits;
  double re = static_cast<double>((w >> (exponent_bits + mantissa_bits)) & mantissa_mask);
  double im = static_cast<double>((w >> exponent_bits) & mantissa_mask);
  if (w & (1u << (exponent_bits + 2 * mantissa_bits - 1))) re = -re;
  if (w & (1u << (exponent_bits + mantissa_bits - 1))) im = -im;
  return {static_cast<float>(std::ldexp(re, exponent)),
          static_cast<float>(std::ldexp(im, exponent))};
}

int BandwidthMhzOf(uint16_t chanspec) {
  switch ((chanspec >> 11) & 0x7) {
    case 2:
      return 20;
    case 3:
      return 40;
    case 4:
      return 80;
    default:
      return 0;  // 5, 10, 160, 80+80 MHz
  }
}

bool ChannelFitsBand(uint16_t chanspec, int channel) {
  switch (chanspec >> 14) {
    case 0:  // 2.4 GHz
      return channel >= 1 && channel <= 14;
    case 3:  // 5 GHz
      return channel >= 32 && channel <= 177;
    default:
      return false;
  }
}

std::vector<int> TonesWithout(int max_k, int lowest_excluded, int highest_excluded) {
  std::vector<int> k;
  for (int i = -max_k; i <= max_k; ++i) {
    if (i >= lowest_excluded && i <= highest_excluded) continue;
    k.push_back(i);
  }
  return k;
}

}  // namespace

bool ParseNexmonChip(const std::string& name, NexmonChip* chip) {
  for (NexmonChip c : {NexmonChip::kAuto, NexmonChip::kBcm4339, NexmonChip::kBcm43455c0,
                       NexmonChip::kBcm4358, NexmonChip::kBcm4366c0}) {
    if (name == ToString(c) || name == std::string("bcm") + ToString(c)) {
      *chip = c;
      return true;
    }
  }
  return false;
}

const char* ToString(NexmonChip chip) {
  switch (chip) {
    case NexmonChip::kAuto:
      return "auto";
    case NexmonChip::kBcm4339:
      return "4339";
    case NexmonChip::kBcm43455c0:
      return "43455c0";
    case NexmonChip::kBcm4358:
      return "4358";
    case NexmonChip::kBcm4366c0:
      return "4366c0";
  }
  return "?";
}

NexmonChip ChipFromField(uint16_t field) {
  switch (field) {
    case 1:
      return NexmonChip::kBcm4339;
    case 3:
      return NexmonChip::kBcm4358;
    case 101:
      return NexmonChip::kBcm43455c0;
    case 106:
      return NexmonChip::kBcm4366c0;
    default:
      return NexmonChip::kAuto;
  }
}

const char* ToString(NexmonFrameError e) {
  switch (e) {
    case NexmonFrameError::kOk:
      return "ok";
    case NexmonFrameError::kTooShort:
      return "too_short";
    case NexmonFrameError::kBadMagic:
      return "bad_magic";
    case NexmonFrameError::kUnknownChip:
      return "unknown_chip";
    case NexmonFrameError::kBadBandwidth:
      return "bad_bandwidth";
    case NexmonFrameError::kBadChanspec:
      return "bad_chanspec";
    case NexmonFrameError::kWrongLength:
      return "wrong_length";
  }
  return "?";
}

size_t NexmonFrame::BinOf(int k) const {
  const int n = static_cast<int>(bins.size());
  return static_cast<size_t>(k < 0 ? k + n : k);
}

std::string NexmonFrame::MacString() const {
  char s[18];
  std::snprintf(s, sizeof(s), "%02x:%02x:%02x:%02x:%02x:%02x", mac[0], mac[1], mac[2], mac[3],
                mac[4], mac[5]);
  return s;
}

NexmonFrameError DecodeNexmonFrame(const uint8_t* data, size_t size, NexmonChip chip,
                                   NexmonFrame* f) {
  if (size < kNexmonHeaderBytes) return NexmonFrameError::kTooShort;
  if (LoadLe16(data) != kNexmonMagic) return NexmonFrameError::kBadMagic;
  f->rssi_dbm = static_cast<int8_t>(data[2]);
  f->frame_control = data[3];
  for (size_t i = 0; i < 6; ++i) f->mac[i] = data[4 + i];
  f->sequence_control = LoadLe16(data + 10);
  const uint16_t core_stream = LoadLe16(data + 12);
  f->core = core_stream & 0x7;
  f->spatial_stream = (core_stream >> 3) & 0x7;
  f->chanspec = LoadLe16(data + 14);
  f->chip_field = LoadLe16(data + 16);
  f->chip = chip == NexmonChip::kAuto ? ChipFromField(f->chip_field) : chip;
  if (f->chip == NexmonChip::kAuto) return NexmonFrameError::kUnknownChip;
  f->bandwidth_mhz = BandwidthMhzOf(f->chanspec);
  if (f->bandwidth_mhz == 0) return NexmonFrameError::kBadBandwidth;
  f->channel = f->chanspec & 0xff;
  if (!ChannelFitsBand(f->chanspec, f->channel)) return NexmonFrameError::kBadChanspec;
  const size_t n = static_cast<size_t>(f->bandwidth_mhz) * 16 / 5;  // 3.2 bins per MHz
  if (size - kNexmonHeaderBytes != 4 * n) return NexmonFrameError::kWrongLength;
  f->bins.resize(n);
  const uint8_t* csi = data + kNexmonHeaderBytes;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* w = csi + 4 * i;
    switch (f->chip) {
      case NexmonChip::kBcm4339:
      case NexmonChip::kBcm43455c0:
        f->bins[i] = {static_cast<float>(static_cast<int16_t>(LoadLe16(w))),
                      static_cast<float>(static_cast<int16_t>(LoadLe16(w + 2)))};
        break;
      case NexmonChip::kBcm4358:
        f->bins[i] = UnpackFloatWord(LoadLe32(w), 9, 5);
        break;
      case NexmonChip::kBcm4366c0:
      case NexmonChip::kAuto:  // excluded above
        f->bins[i] = UnpackFloatWord(LoadLe32(w), 12, 6);
        break;
    }
  }
  return NexmonFrameError::kOk;
}

const std::vector<int>& NexmonUsableTones(int bandwidth_mhz) {
  static const std::vector<int> k20 = TonesWithout(26, 0, 0);
  static const std::vector<int> k40 = TonesWithout(58, -1, 2);
  static const std::vector<int> k80 = TonesWithout(122, -1, 2);
  static const std::vector<int> none;
  switch (bandwidth_mhz) {
    case 20:
      return k20;
    case 40:
      return k40;
    case 80:
      return k80;
    default:
      return none;
  }
}

}  // namespace viwid::tool
