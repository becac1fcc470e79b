// TUM trajectory files: one pose per line, `t x y z qx qy qz qw`, t in
// seconds, position in metres, quaternion (x, y, z, w) rotating body into the
// parent frame; `#` starts a comment. The format evo and most SLAM tooling
// read.
//
// Timestamps are parsed exactly from their decimal text into int64
// nanoseconds (a double cannot hold 1.7e9 s to the nanosecond), so writing and
// reading back is lossless.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace viwid::tool {

struct StampedPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
using Trajectory = std::vector<StampedPose>;

// What reading a file found besides the poses. Out-of-order lines are sorted
// into place (stable), repeated timestamps keep the first pose.
struct TumReadReport {
  size_t lines = 0;                 // lines in the file
  size_t poses = 0;                 // poses returned
  size_t out_of_order = 0;          // lines whose time was below the previous line's
  size_t duplicate_times = 0;       // lines dropped for repeating a timestamp
  int first_out_of_order_line = 0;  // 1-based; 0 = none
};

// Reads a TUM file. Throws viwid::tool::InputError ("FILE:LINE: reason") on a
// malformed line: wrong field count, a field that is not a finite number, a
// quaternion whose norm is not within 1e-2 of 1 (nearly unit ones are
// normalized), a negative or unparsable time.
Trajectory ReadTum(const std::string& path, TumReadReport* report = nullptr);
// Same, from text (for tests and stdin); `name` is used in error messages.
Trajectory ParseTum(const std::string& text, const std::string& name,
                    TumReadReport* report = nullptr);

// Writes a TUM file (nanosecond time resolution, 9 significant decimals for
// positions and quaternions). Throws InputError when the file can't be written.
void WriteTum(const std::string& path, const Trajectory& trajectory);
std::string FormatTum(const Trajectory& trajectory);

// Parses a non-negative seconds string into nanoseconds: plain decimals
// ("12", "1700000000.123456789") exactly, exponent forms ("1.7e9") through
// long double. False if malformed, negative or out of range. Digits beyond
// nanoseconds are rounded.
bool ParseSecondsToNs(const std::string& text, int64_t* t_ns);
// Why ParseSecondsToNs refused `text`, for "FILE:LINE: reason" messages: a
// negative time is named as such (sensor times are >= 0 on the wire, so a log
// whose clock starts below 0 must be shifted by its user), anything else is
// "not a non-negative number of seconds".
std::string BadSecondsReason(const std::string& text);
// Formats nanoseconds as seconds with 9 decimals ("1700000000.000000000").
std::string FormatNsAsSeconds(int64_t t_ns);

}  // namespace viwid::tool
