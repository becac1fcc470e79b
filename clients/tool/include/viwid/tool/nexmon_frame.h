// One nexmon_csi UDP payload -> a plain struct. No sockets, no pcap: the pcap
// import (nexmon_pcap.h) and the live bridge (`viwid nexmon`) share it.
//
// The layout (nexmon_csi's csi_extractor.c, struct csi_udp_frame, after the
// Ethernet/IPv4/UDP headers; little-endian, as the ARM firmware writes it):
//
//   offset  size  field
//        0     2  magic 0x1111
//        2     1  RSSI, int8 dBm
//        3     1  802.11 frame control (first byte)
//        4     6  source MAC (the second address of the frame)
//       10     2  sequence control of the frame (sequence << 4 | fragment)
//       12     2  core (bits 0..2) and spatial stream (bits 3..5)
//       14     2  chanspec (bits 0..7 centre channel, 11..13 bandwidth, 14..15 band)
//       16     2  chip (firmware_version.h: 1 bcm4339, 3 bcm4358, 101 bcm43455c0,
//                 106 bcm4366c0)
//       18  4*N   CSI, one 32-bit word per FFT bin, N = 64 / 128 / 256 at 20 / 40 / 80 MHz
//
// One frame carries one core x spatial stream; a packet received with four
// cores arrives as four frames with the same MAC and sequence (see
// nexmon_assembler.h). CSI words by chip:
//   bcm4339, bcm43455c0: int16 real, then int16 imaginary.
//   bcm4358, bcm4366c0: packed floating point, bits from the top:
//     sign_re, mantissa_re (M-1 bits), sign_im, mantissa_im (M-1 bits), exponent (E bits,
//     two's complement), with (M, E) = (9, 5) on bcm4358 and (12, 6) on bcm4366c0; the
//     value is +-mantissa * 2^exponent (the bit counts of nexmon's unpack_float, which
//     the extractor's comment describes with one more mantissa bit).
// The bins are in FFT order (bin 0 = DC, bins N/2.. = negative frequencies);
// `bins` keeps that order and BinOf() maps a subcarrier index k to it.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace viwid::tool {

inline constexpr uint16_t kNexmonMagic = 0x1111;
inline constexpr size_t kNexmonHeaderBytes = 18;

enum class NexmonChip { kAuto, kBcm4339, kBcm43455c0, kBcm4358, kBcm4366c0 };
// "auto", "4339", "43455c0", "4358", "4366c0"; false if unknown.
bool ParseNexmonChip(const std::string& name, NexmonChip* chip);
const char* ToString(NexmonChip chip);
// The chip of the frame's chip field, kAuto if the value is unknown.
NexmonChip ChipFromField(uint16_t field);

// Why a payload is not a usable nexmon frame. Stable snake_case names
// (ToString): they appear in the tools' counters.
enum class NexmonFrameError {
  kOk,
  kTooShort,          // fewer than 18 header bytes
  kBadMagic,          // the first two bytes are not 0x1111
  kUnknownChip,       // chip field unknown and no chip given
  kBadBandwidth,      // chanspec bandwidth other than 20/40/80 MHz
  kBadChanspec,       // channel 0, or a channel outside its band (2.4 GHz: 1..14, 5 GHz: 32..177)
  kWrongLength,       // CSI bytes are not 4 x the FFT size of the chanspec's bandwidth
};
inline constexpr size_t kNumNexmonFrameErrors = 7;
const char* ToString(NexmonFrameError e);

struct NexmonFrame {
  int8_t rssi_dbm = 0;
  uint8_t frame_control = 0;
  std::array<uint8_t, 6> mac{};
  uint16_t sequence_control = 0;  // as received: sequence << 4 | fragment
  int core = 0;                   // 0..7
  int spatial_stream = 0;         // 0..7
  uint16_t chanspec = 0;
  uint16_t chip_field = 0;
  NexmonChip chip = NexmonChip::kAuto;  // the format the CSI was decoded with
  int channel = 0;                // centre channel number (e.g. 42 at 80 MHz)
  int bandwidth_mhz = 0;          // 20, 40, 80
  std::vector<std::complex<float>> bins;  // N values, FFT order

  // Index into `bins` of subcarrier k (-N/2 <= k < N/2).
  size_t BinOf(int k) const;
  std::string MacString() const;  // "aa:bb:cc:dd:ee:ff"
};

// Decodes `size` bytes. `chip` kAuto reads the chip field; any other value
// decodes the CSI in that chip's format whatever the field says (firmware
// builds that write another chip number). Never throws; on an error *frame
// is unspecified.
NexmonFrameError DecodeNexmonFrame(const uint8_t* data, size_t size, NexmonChip chip,
                                   NexmonFrame* frame);

// The subcarriers a frame of this bandwidth carries usable CSI for, ascending
// (the CsiPacket's custom table): 20 MHz -26..26 without 0 (52; the tones of
// legacy and HT/VHT frames alike); 40 MHz -58..58 without -1..2 (113);
// 80 MHz -122..122 without -1..2 (241). Left out besides guards and DC: the
// bins the extractor overwrites with the PHY status of the frame (three
// words: bins 0..2 at 40/80 MHz, i.e. k = 0..2; bins 28..30 at 20 MHz, i.e.
// k = 28..30, beyond the 26 kept).
const std::vector<int>& NexmonUsableTones(int bandwidth_mhz);

}  // namespace viwid::tool
