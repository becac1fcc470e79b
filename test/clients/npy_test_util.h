// Builds .npy bytes and .npz archives in tests (what numpy.save / savez write).
#pragma once

#include <zip.h>

#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace viwid::tool::testing {

// A version 1.0 .npy with the given dtype descriptor, shape and raw data.
inline std::string MakeNpy(const std::string& descr, const std::vector<size_t>& shape,
                           const std::string& data, bool fortran = false) {
  std::string sh = "(";
  for (size_t d : shape) sh += std::to_string(d) + ", ";
  if (shape.size() > 1) sh.resize(sh.size() - 2);
  sh += ")";
  std::string header = "{'descr': '" + descr +
                       "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + sh +
                       ", }";
  // numpy pads with spaces to a multiple of 64 bytes including the 10-byte preamble.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

template <typename T>
std::string Bytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// Writes an .npz (zip, deflated) with members "<key>.npy".
inline void WriteNpz(const std::string& path, const std::map<std::string, std::string>& members) {
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!z) throw std::runtime_error("zip_open failed");
  std::vector<std::string> keep;  // buffers must live until zip_close
  keep.reserve(members.size());
  for (const auto& [key, bytes] : members) {
    keep.push_back(bytes);
    zip_source_t* s = zip_source_buffer(z, keep.back().data(), keep.back().size(), 0);
    if (!s || zip_file_add(z, (key + ".npy").c_str(), s, ZIP_FL_OVERWRITE) < 0) {
      zip_source_free(s);
      zip_discard(z);
      throw std::runtime_error("zip_file_add failed");
    }
  }
  if (zip_close(z) != 0) throw std::runtime_error("zip_close failed");
}

}  // namespace viwid::tool::testing
