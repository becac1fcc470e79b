#include "viwid/tool/npz_csi.h"

#include <algorithm>
#include <cmath>

#include "viwid/io/validate.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/npy.h"

namespace viwid::tool {
namespace {

// A per-file scalar or per-packet entry of an optional metadata array.
const NpyArray* Optional(const std::map<std::string, NpyArray>& m, const char* a,
                         const char* b = "") {
  auto it = m.find(a);
  if (it == m.end() && b[0] != '\0') it = m.find(b);
  return it == m.end() ? nullptr : &it->second;
}

size_t EntryIndex(const NpyArray& a, size_t packet, size_t packets, const std::string& what) {
  if (a.size() == 1) return 0;
  if (a.size() == packets) return packet;
  throw InputError(what + " holds " + std::to_string(a.size()) + " entries; expected 1 or " +
                   std::to_string(packets));
}

// Subcarrier count -> (bandwidth MHz, table); false if unknown.
bool LayoutOf(size_t n, int* mhz, v1::SubcarrierTable* table) {
  switch (n) {
    case 52:
      *mhz = 20;
      *table = v1::SUBCARRIER_TABLE_VHT20_DATA;
      return true;
    case 108:
      *mhz = 40;
      *table = v1::SUBCARRIER_TABLE_VHT40_DATA;
      return true;
    case 234:
      *mhz = 80;
      *table = v1::SUBCARRIER_TABLE_VHT80_DATA;
      return true;
    case 64:
      *mhz = 20;
      *table = v1::SUBCARRIER_TABLE_FULL_FFT;
      return true;
    case 128:
      *mhz = 40;
      *table = v1::SUBCARRIER_TABLE_FULL_FFT;
      return true;
    case 256:
      *mhz = 80;
      *table = v1::SUBCARRIER_TABLE_FULL_FFT;
      return true;
    default:
      return false;
  }
}

// A channel number or bandwidth read from the file (any numeric dtype):
// a whole number in 0..10000, else an error naming it (a cast of NaN or of
// a huge value to int is undefined).
int SmallInt(double v, const std::string& what) {
  if (!(v >= 0 && v <= 10000) || v != std::floor(v)) {
    throw InputError(what + " is not a whole number in 0..10000");
  }
  return static_cast<int>(v);
}

std::string Stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace

v1::Bandwidth BandwidthOfMhz(int mhz) {
  switch (mhz) {
    case 20:
      return v1::BANDWIDTH_20MHZ;
    case 40:
      return v1::BANDWIDTH_40MHZ;
    case 80:
      return v1::BANDWIDTH_80MHZ;
    default:
      return v1::BANDWIDTH_UNSPECIFIED;
  }
}

std::vector<v1::CsiPacket> ReadNpzCsi(const std::string& path, const NpzCsiOptions& options,
                                      NpzCsiReport* report) {
  const std::map<std::string, NpyArray> m = ReadNpz(path);
  auto need = [&](const char* key) -> const NpyArray& {
    auto it = m.find(key);
    if (it == m.end()) throw InputError(path + ": no array '" + key + "'");
    if (!it->second.is_numeric()) throw InputError(path + ": array '" + key + "' is not numeric");
    return it->second;
  };
  const NpyArray& h = need("H");
  const NpyArray& rssi = need("rssi");
  const NpyArray& t = need("t");
  if (h.kind != 'c') throw InputError(path + ": H must be complex (complex64 or complex128)");
  if (h.shape.size() != 3 && h.shape.size() != 4) {
    throw InputError(path +
                     ": H must have shape [packets, subcarriers, rx, tx] or "
                     "[packets, subcarriers, rx]");
  }
  const size_t packets = h.shape[0], n_sc = h.shape[1], n_rx = h.shape[2];
  const size_t n_tx = h.shape.size() == 4 ? h.shape[3] : 1;
  // Before any packet is built: the input checks would refuse every one.
  const io::ValidationLimits limits;
  if (n_rx < 1 || n_rx > limits.max_rx || n_tx < 1 || n_tx > limits.max_tx) {
    throw InputError(path + ": H has " + std::to_string(n_rx) + " rx and " + std::to_string(n_tx) +
                     " tx; supported are 1.." + std::to_string(limits.max_rx) + " rx and 1.." +
                     std::to_string(limits.max_tx) + " tx");
  }
  if (rssi.size() != packets || t.size() != packets) {
    throw InputError(path + ": rssi and t need one entry per packet (" + std::to_string(packets) +
                     "), got " + std::to_string(rssi.size()) + " and " + std::to_string(t.size()));
  }
  int layout_mhz = 0;
  v1::SubcarrierTable table = v1::SUBCARRIER_TABLE_UNSPECIFIED;
  if (!LayoutOf(n_sc, &layout_mhz, &table)) {
    throw InputError(path + ": " + std::to_string(n_sc) +
                     " subcarriers is not a known layout (52/108/234 data tones or "
                     "64/128/256 FFT bins)");
  }
  const NpyArray* mac = Optional(m, "mac");
  const NpyArray* chan = Optional(m, "chan", "channel");
  const NpyArray* bw = Optional(m, "bw");
  const bool t_is_ns = t.kind == 'i' || t.kind == 'u';

  std::vector<v1::CsiPacket> out;
  out.reserve(packets);
  NpzCsiReport rep;
  int64_t last_t = INT64_MIN;
  const size_t per_packet = n_sc * n_rx * n_tx;
  for (size_t p = 0; p < packets; ++p) {
    const std::string where = path + ": packet " + std::to_string(p);
    v1::CsiPacket pkt;
    const double tv = t.AsDouble(p);
    // Integer t counts ns, floating t seconds; either must fit int64 ns.
    const double t_ns = t_is_ns ? tv : tv * 1e9;
    if (!std::isfinite(tv) || tv <= 0 || !(t_ns < 9.2e18)) {
      throw InputError(where + ": time is not a positive number of " +
                       (t_is_ns ? "ns" : "seconds") + " within the int64 ns range");
    }
    // Integer ns exactly: through a double, Unix-time ns round to ~256 ns.
    pkt.set_timestamp_ns(t_is_ns ? t.AsInt64(p) : std::llround(t_ns));
    std::string id = options.ap_id;
    if (id.empty() && mac) {
      if (mac->is_numeric()) throw InputError(path + ": 'mac' must be a string array");
      id = mac->AsString(EntryIndex(*mac, p, packets, path + ": mac"));
    }
    if (id.empty()) id = Stem(path);
    pkt.set_transmitter_mac(id);
    pkt.set_receiver_id(options.receiver_id);
    int channel = options.channel;
    if (channel == 0 && chan) {
      channel = SmallInt(chan->AsDouble(EntryIndex(*chan, p, packets, path + ": chan")),
                         where + ": chan");
    }
    if (channel <= 0) {
      throw InputError(path + ": no channel number (array 'chan' or option --csi-channel)");
    }
    pkt.set_channel(static_cast<uint32_t>(channel));
    int mhz = options.bandwidth_mhz;
    if (mhz == 0 && bw)
      mhz = SmallInt(bw->AsDouble(EntryIndex(*bw, p, packets, path + ": bw")), where + ": bw");
    if (mhz == 0) mhz = layout_mhz;
    if (mhz != layout_mhz) {
      throw InputError(where + ": " + std::to_string(n_sc) + " subcarriers do not fit " +
                       std::to_string(mhz) + " MHz");
    }
    pkt.set_bandwidth(BandwidthOfMhz(mhz));
    pkt.set_subcarrier_table(table);
    pkt.set_num_rx(static_cast<uint32_t>(n_rx));
    pkt.set_num_tx(static_cast<uint32_t>(n_tx));
    // H[p] is already subcarrier-major, then rx, then tx: the wire order.
    pkt.mutable_csi()->Reserve(static_cast<int>(2 * per_packet));
    for (size_t k = 0; k < per_packet; ++k) {
      const std::complex<double> v = h.AsComplex(p * per_packet + k);
      pkt.add_csi(static_cast<float>(v.real()));
      pkt.add_csi(static_cast<float>(v.imag()));
    }
    pkt.set_rssi_dbm(rssi.AsDouble(p));
    pkt.set_sequence(p);
    const io::Validation v = io::ValidateCsiPacket(pkt);
    if (!v.ok()) {
      // Real captures hold the odd empty or all-zero packet: skip and count
      // it rather than refuse the whole file.
      if (rep.rejected == 0) {
        rep.first_rejected = where + ": " + io::ToString(v.reason) + " in " + v.field;
      }
      ++rep.rejected;
      continue;
    }
    if (pkt.timestamp_ns() < last_t) {
      if (rep.out_of_order == 0) rep.first_out_of_order_packet = p;
      ++rep.out_of_order;
    }
    last_t = pkt.timestamp_ns();
    out.push_back(std::move(pkt));
  }
  std::stable_sort(out.begin(), out.end(), [](const v1::CsiPacket& a, const v1::CsiPacket& b) {
    return a.timestamp_ns() < b.timestamp_ns();
  });
  rep.packets = out.size();
  if (report) *report = rep;
  return out;
}

}  // namespace viwid::tool
