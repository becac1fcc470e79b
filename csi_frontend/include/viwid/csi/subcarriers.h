// 802.11ac subcarrier tables and channel frequencies (DESIGN §4).
// Subcarrier index k means frequency f_c + k * 312.5 kHz, f_c the centre of
// the (20/40/80 MHz) channel.
#pragma once

#include <optional>
#include <vector>

#include "viwid/csi/types.h"

namespace viwid::csi {

constexpr double kSubcarrierSpacingHz = 312.5e3;

// FFT size of the bandwidth: 64 / 128 / 256; 0 for kUnknown.
int FftSize(Bandwidth bw);
// Bandwidth in MHz: 20 / 40 / 80; 0 for kUnknown.
int BandwidthMhz(Bandwidth bw);

// VHT data tones, ascending (pilots, DC and guards removed):
//   20 MHz:  52 = -28..28 minus 0, +-7, +-21
//   40 MHz: 108 = -58..58 minus -1..1, +-11, +-25, +-53
//   80 MHz: 234 = -122..122 minus -1..1, +-11, +-39, +-75, +-103
// Empty for kUnknown.
const std::vector<int>& DataSubcarriers(Bandwidth bw);
// Every FFT bin as nexmon reports it after fftshift: -N/2 .. N/2-1.
const std::vector<int>& FullFftSubcarriers(Bandwidth bw);

// Centre frequency (Hz) of an 802.11 channel number:
//   2.4 GHz: 1..13 -> 2407 + 5 ch MHz, 14 -> 2484 MHz;
//   5 GHz: 32..177 -> 5000 + 5 ch MHz (for 40/80 MHz use the channel number
//   of the wide channel's centre, e.g. 42 -> 5210 MHz).
// nullopt for any other number.
std::optional<double> ChannelCenterFrequencyHz(int channel);

// nexmon's 80 MHz CSI has the lowest 20 MHz sub-band, k = -128..-65 (raw
// bins 0..63 of its fftshifted 256-bin output), sign-flipped against the
// other three (the VHT-LTF gamma rotation). True for those k at 80 MHz.
bool IsNexmonFlippedSubcarrier(Bandwidth bw, int k);

}  // namespace viwid::csi
