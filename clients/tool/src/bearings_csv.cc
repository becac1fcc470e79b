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

constexpr const char* kColumns[4] = {"t", "ap_id", "bearing_rad", "rssi_dbm"};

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
  int64_t last_t = INT64_MIN;
  const io::ValidationLimits limits;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string body = Trim(StripComment(line, '#'));
    if (body.empty()) continue;
    const std::vector<std::string> f = SplitFields(body, ',');
    if (!header_seen) {
      if (f.size() < 4 || f[0] != kColumns[0] || f[1] != kColumns[1] || f[2] != kColumns[2] ||
          f[3] != kColumns[3]) {
        throw InputError(name, lineno, "expected the header 't,ap_id,bearing_rad,rssi_dbm'");
      }
      header_seen = true;
      continue;
    }
    if (f.size() < 4) {
      throw InputError(
          name, lineno,
          "expected 4 fields 't,ap_id,bearing_rad,rssi_dbm', got " + std::to_string(f.size()));
    }
    CsvBearing b;
    if (!ParseSecondsToNs(f[0], &b.t_ns) || b.t_ns <= 0) {
      throw InputError(name, lineno, "time '" + f[0] + "' is not a positive number of seconds");
    }
    if (!io::IsValidIdentifier(f[1], limits.max_identifier_chars)) {
      throw InputError(name, lineno, "ap_id '" + f[1] + "' is not 1..64 printable characters without a comma");
    }
    b.ap_id = f[1];
    if (!ParseFiniteDouble(f[2], &b.azimuth_rad)) {
      throw InputError(name, lineno, "bearing_rad '" + f[2] + "' is not a finite number");
    }
    if (std::abs(b.azimuth_rad) > 100.0) {
      // Likely degrees or garbage; wrapping would hide the mistake.
      throw InputError(name, lineno, "bearing_rad " + f[2] + " is not an angle in radians");
    }
    b.azimuth_rad = WrapPi(b.azimuth_rad);
    if (!ParseFiniteDouble(f[3], &b.rssi_dbm) || b.rssi_dbm < limits.min_rssi_dbm ||
        b.rssi_dbm > limits.max_rssi_dbm) {
      throw InputError(name, lineno, "rssi_dbm '" + f[3] + "' is not a number in [-150, 30]");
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
