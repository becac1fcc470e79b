#include "viwid/tool/tum.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "viwid/tool/errors.h"
#include "viwid/tool/text.h"

namespace viwid::tool {

bool ParseSecondsToNs(const std::string& text, int64_t* t_ns) {
  if (text.empty()) return false;
  const bool plain = text.find_first_not_of("0123456789.") == std::string::npos &&
                     std::count(text.begin(), text.end(), '.') <= 1 && text != ".";
  if (!plain) {
    // Exponent form or garbage: long double has 64 mantissa bits, enough for
    // nanoseconds of present-day epoch times.
    char* end = nullptr;
    const long double v = std::strtold(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v) || v < 0 || v > 9.2e9L) {
      return false;
    }
    *t_ns = static_cast<int64_t>(std::llround(v * 1e9L));
    return true;
  }
  const size_t dot = text.find('.');
  const std::string whole = text.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : text.substr(dot + 1);
  if (whole.size() > 10) return false;  // > 9.2e9 s does not fit int64 ns
  int64_t seconds = whole.empty() ? 0 : std::stoll(whole);
  bool round_up = frac.size() > 9 && frac[9] >= '5';
  frac.resize(9, '0');
  int64_t nanos = std::stoll(frac) + (round_up ? 1 : 0);
  if (seconds > INT64_MAX / 1000000000 - 1) return false;
  *t_ns = seconds * 1000000000 + nanos;
  return true;
}

std::string BadSecondsReason(const std::string& text) {
  char* end = nullptr;
  const long double v = std::strtold(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(v) && v < 0) {
    return "time '" + text +
           "' is negative: sensor times must be >= 0 (shift the log's clock to start at 0 or "
           "later)";
  }
  return "time '" + text + "' is not a non-negative number of seconds";
}

std::string FormatNsAsSeconds(int64_t t_ns) {
  char buf[48];
  const char* sign = t_ns < 0 ? "-" : "";
  const uint64_t a =
      t_ns < 0 ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  std::snprintf(buf, sizeof(buf), "%s%" PRIu64 ".%09" PRIu64, sign, a / 1000000000u,
                a % 1000000000u);
  return buf;
}

Trajectory ParseTum(const std::string& text, const std::string& name, TumReadReport* report) {
  TumReadReport rep;
  Trajectory out;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  int64_t last_t = INT64_MIN;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string body = StripComment(line, '#');
    const std::vector<std::string> f = SplitWhitespace(body);
    if (f.empty()) continue;
    if (f.size() != 8) {
      throw InputError(name, lineno,
                       "expected 8 fields 't x y z qx qy qz qw', got " + std::to_string(f.size()));
    }
    StampedPose p;
    if (!ParseSecondsToNs(f[0], &p.t_ns)) {
      throw InputError(name, lineno, BadSecondsReason(f[0]));
    }
    double v[7];
    for (int i = 0; i < 7; ++i) {
      if (!ParseFiniteDouble(f[i + 1], &v[i])) {
        throw InputError(
            name, lineno,
            "field " + std::to_string(i + 2) + " '" + f[i + 1] + "' is not a finite number");
      }
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // w, x, y, z
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-2) {
      throw InputError(name, lineno, "quaternion norm " + std::to_string(norm) + " is not 1");
    }
    q.normalize();
    p.pose = Eigen::Isometry3d::Identity();
    p.pose.linear() = q.toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    if (p.t_ns < last_t) {
      ++rep.out_of_order;
      if (rep.first_out_of_order_line == 0) rep.first_out_of_order_line = lineno;
    }
    last_t = p.t_ns;
    out.push_back(p);
  }
  rep.lines = static_cast<size_t>(lineno);
  std::stable_sort(out.begin(), out.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t_ns < b.t_ns; });
  // Repeated timestamps: keep the first (a stable sort keeps file order).
  auto last = std::unique(out.begin(), out.end(), [](const StampedPose& a, const StampedPose& b) {
    return a.t_ns == b.t_ns;
  });
  rep.duplicate_times = static_cast<size_t>(out.end() - last);
  out.erase(last, out.end());
  rep.poses = out.size();
  if (report) *report = rep;
  return out;
}

Trajectory ReadTum(const std::string& path, TumReadReport* report) {
  return ParseTum(ReadFileText(path), path, report);
}

std::string FormatTum(const Trajectory& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * 110);
  char buf[256];
  for (const StampedPose& p : trajectory) {
    const Eigen::Vector3d t = p.pose.translation();
    Eigen::Quaterniond q(p.pose.rotation());
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign for diffs
    std::snprintf(buf, sizeof(buf), " %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", t.x(), t.y(), t.z(),
                  q.x(), q.y(), q.z(), q.w());
    out += FormatNsAsSeconds(p.t_ns);
    out += buf;
  }
  return out;
}

void WriteTum(const std::string& path, const Trajectory& trajectory) {
  WriteFileText(path, FormatTum(trajectory));
}

}  // namespace viwid::tool
