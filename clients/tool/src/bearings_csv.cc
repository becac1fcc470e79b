#include "viwid/tool/bearings_csv.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "viwid/io/validate.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

// Columns are found by their header name; the first four are required.
enum Column { kTime, kApId, kBearing, kRssi, kAmbiguous, kColumnCount };
constexpr const char* kColumns[kColumnCount] = {"t", "ap_id", "bearing_rad", "rssi_dbm",
                                                "front_back_ambiguous"};
constexpr int kRequiredColumns = 4;

// Where each known column is in the file (-1: absent), from the header row.
struct Layout {
  int index[kColumnCount] = {-1, -1, -1, -1, -1};
  size_t fields_needed = 0;  // 1 + the largest index in use
};

Layout ParseHeader(const std::vector<std::string>& f, const std::string& name, int lineno) {
  Layout l;
  for (size_t i = 0; i < f.size(); ++i) {
    for (int c = 0; c < kColumnCount; ++c) {
      if (f[i] != kColumns[c]) continue;
      if (l.index[c] >= 0) {
        throw InputError(name, lineno, "column '" + f[i] + "' is named twice in the header");
      }
      l.index[c] = static_cast<int>(i);
      l.fields_needed = std::max(l.fields_needed, i + 1);
    }
  }
  for (int c = 0; c < kRequiredColumns; ++c) {
    if (l.index[c] < 0) {
      throw InputError(name, lineno,
                       std::string("the header has no column '") + kColumns[c] +
                           "' (expected a header naming t,ap_id,bearing_rad,rssi_dbm in any "
                           "order, optionally front_back_ambiguous)");
    }
  }
  return l;
}

double WrapPi(double a) {
  // (-pi, pi]: remainder gives [-pi, pi], move -pi to pi.
  double w = std::remainder(a, 2.0 * M_PI);
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

}  // namespace

std::vector<CsvBearing> ParseBearingsCsv(const std::string& text, const std::string& name,
                                         BearingsReadReport* report) {
  BearingsReadReport rep;
  std::vector<CsvBearing> out;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool header_seen = false;
  Layout layout;
  int64_t last_t = INT64_MIN;
  const io::ValidationLimits limits;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string body = Trim(StripComment(line, '#'));
    if (body.empty()) continue;
    const std::vector<std::string> f = SplitFields(body, ',');
    if (!header_seen) {
      layout = ParseHeader(f, name, lineno);
      header_seen = true;
      continue;
    }
    if (f.size() < layout.fields_needed) {
      throw InputError(name, lineno,
                       "expected at least " + std::to_string(layout.fields_needed) +
                           " fields (as the header's columns), got " + std::to_string(f.size()));
    }
    const std::string& t = f[static_cast<size_t>(layout.index[kTime])];
    const std::string& ap_id = f[static_cast<size_t>(layout.index[kApId])];
    const std::string& bearing = f[static_cast<size_t>(layout.index[kBearing])];
    const std::string& rssi = f[static_cast<size_t>(layout.index[kRssi])];
    CsvBearing b;
    if (!ParseSecondsToNs(t, &b.t_ns)) throw InputError(name, lineno, BadSecondsReason(t));
    if (!io::IsValidIdentifier(ap_id, limits.max_identifier_chars)) {
      throw InputError(name, lineno,
                       "ap_id '" + ap_id + "' is not 1..64 printable characters without a comma");
    }
    b.ap_id = ap_id;
    if (!ParseFiniteDouble(bearing, &b.azimuth_rad)) {
      throw InputError(name, lineno, "bearing_rad '" + bearing + "' is not a finite number");
    }
    if (std::abs(b.azimuth_rad) > 100.0) {
      // Likely degrees or garbage; wrapping would hide the mistake.
      throw InputError(name, lineno, "bearing_rad " + bearing + " is not an angle in radians");
    }
    b.azimuth_rad = WrapPi(b.azimuth_rad);
    if (!ParseFiniteDouble(rssi, &b.rssi_dbm) || b.rssi_dbm < limits.min_rssi_dbm ||
        b.rssi_dbm > limits.max_rssi_dbm) {
      throw InputError(name, lineno, "rssi_dbm '" + rssi + "' is not a number in [-150, 30]");
    }
    if (layout.index[kAmbiguous] >= 0) {
      const std::string& a = f[static_cast<size_t>(layout.index[kAmbiguous])];
      if (a != "0" && a != "1") {
        throw InputError(name, lineno, "front_back_ambiguous '" + a + "' is not 0 or 1");
      }
      b.front_back_ambiguous = a == "1";
    }
    if (b.t_ns < last_t) {
      ++rep.out_of_order;
      if (rep.first_out_of_order_line == 0) rep.first_out_of_order_line = lineno;
    }
    last_t = b.t_ns;
    out.push_back(std::move(b));
  }
  if (!header_seen) throw InputError(name, lineno == 0 ? 1 : lineno, "empty file: no header");
  rep.lines = static_cast<size_t>(lineno);
  std::stable_sort(out.begin(), out.end(),
                   [](const CsvBearing& a, const CsvBearing& b) { return a.t_ns < b.t_ns; });
  rep.bearings = out.size();
  if (report) *report = rep;
  return out;
}

std::vector<CsvBearing> ReadBearingsCsv(const std::string& path, BearingsReadReport* report) {
  return ParseBearingsCsv(ReadFileText(path), path, report);
}

}  // namespace viwid::tool
