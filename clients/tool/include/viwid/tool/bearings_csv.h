// Bearings as CSV, for users whose own frontend computes angles of arrival:
//
//   t,ap_id,bearing_rad,rssi_dbm[,front_back_ambiguous]
//   1700000000.10,aa:bb:cc:dd:ee:01,0.7853,-48.5,1
//
// t in seconds >= 0 (the same clock as the odometry), ap_id any identifier of
// 1..64 printable characters (kept as given: it names the AP in the map),
// bearing the azimuth of the AP in the robot's ARRAY frame, counter-clockwise
// from the array's +x axis (wrapped to (-pi, pi] on import), rssi in dBm,
// front_back_ambiguous (optional) 0 or 1: 1 for a linear array, whose true
// direction may be the mirror image pi - azimuth. The header is required and
// names the columns: they may come in any order, other columns are ignored;
// '#' starts a comment.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace viwid::tool {

struct CsvBearing {
  int64_t t_ns = 0;
  std::string ap_id;
  double azimuth_rad = 0.0;
  double rssi_dbm = 0.0;
  bool front_back_ambiguous = false;
};

struct BearingsReadReport {
  size_t lines = 0;
  size_t bearings = 0;
  size_t out_of_order = 0;          // rows whose time was below the previous row's
  int first_out_of_order_line = 0;  // 1-based; 0 = none
};

// Reads and validates the file; rows are returned sorted by time (stable).
// Throws InputError ("FILE:LINE: reason") on a header without the four
// required columns (or naming one twice), a row with fewer fields than the
// header's columns in use, a negative time, a non-finite number, a bad
// identifier, an RSSI outside [-150, 30] dBm or a front_back_ambiguous other
// than 0 or 1.
std::vector<CsvBearing> ReadBearingsCsv(const std::string& path,
                                        BearingsReadReport* report = nullptr);
std::vector<CsvBearing> ParseBearingsCsv(const std::string& text, const std::string& name,
                                         BearingsReadReport* report = nullptr);

}  // namespace viwid::tool
