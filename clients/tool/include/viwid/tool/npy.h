// A strict reader of numpy's .npy format (format versions 1.0, 2.0, 3.0) and
// of .npz archives (a zip of .npy files, read with libzip).
//
// Accepted: C order (fortran_order False), little-endian or byte-order-free
// dtypes: f4 f8 c8 c16 i1 i2 i4 i8 u1 u2 u4 u8 b1, byte strings S<n> and
// unicode strings U<n>. Everything is checked before use: magic, header
// length, the header dict's keys and syntax, shape entries, and that the data
// size equals the product of the shape times the item size. Object arrays
// (pickles) are refused — loading them would execute code.
#pragma once

#include <complex>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace viwid::tool {

struct NpyArray {
  char kind = 0;         // 'f', 'c', 'i', 'u', 'b', 'S', 'U'
  size_t item_size = 0;  // bytes per element (U: 4 per character)
  std::vector<size_t> shape;
  std::string data;  // raw little-endian element bytes, C order

  size_t size() const;  // number of elements
  // Element i converted (numeric kinds; c returns the real part for AsDouble).
  double AsDouble(size_t i) const;
  std::complex<double> AsComplex(size_t i) const;
  // Element i of an integer (i, u, b) array, exactly (AsDouble rounds beyond
  // 2^53: Unix-time nanoseconds to ~256 ns); u8 values above INT64_MAX wrap,
  // so callers check the range with AsDouble first.
  int64_t AsInt64(size_t i) const;
  // Element i of a string array (S or U; U limited to ASCII, else '?').
  std::string AsString(size_t i) const;
  bool is_numeric() const { return kind != 'S' && kind != 'U'; }
};

// Parses one .npy file's bytes. Throws InputError naming `name` on any defect.
NpyArray ParseNpy(const std::string& bytes, const std::string& name);

// Reads every member "<key>.npy" of an .npz archive (stored or deflated).
// Throws InputError naming the file (and member) on any defect; members that
// are not .npy are ignored. Members over max_member_bytes are refused.
std::map<std::string, NpyArray> ReadNpz(const std::string& path,
                                        uint64_t max_member_bytes = 4ull << 30);

}  // namespace viwid::tool
