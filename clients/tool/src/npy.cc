#include "viwid/tool/npy.h"

#include <cstring>
#include <limits>

#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

// The header is a Python dict literal, e.g.
//   {'descr': '<c8', 'fortran_order': False, 'shape': (10, 234, 4, 1), }
// Parsed with a tiny tokenizer that accepts exactly this grammar.
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& name) : s_(text), name_(name) {}

  void Parse(std::string* descr, bool* fortran, std::vector<size_t>* shape) {
    bool have_descr = false, have_fortran = false, have_shape = false;
    Expect('{');
    for (;;) {
      Skip();
      if (Peek() == '}') break;
      const std::string key = Quoted();
      Expect(':');
      if (key == "descr") {
        *descr = Quoted();
        have_descr = true;
      } else if (key == "fortran_order") {
        *fortran = Bool();
        have_fortran = true;
      } else if (key == "shape") {
        *shape = Tuple();
        have_shape = true;
      } else {
        Fail("unknown header key '" + key + "'");
      }
      Skip();
      if (Peek() == ',') {
        ++i_;
        continue;
      }
      Skip();
      if (Peek() != '}') Fail("expected ',' or '}' in header");
    }
    if (!have_descr || !have_fortran || !have_shape) {
      Fail("header lacks one of 'descr', 'fortran_order', 'shape'");
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& why) const {
    throw InputError(name_ + ": not a valid .npy header: " + why);
  }
  void Skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  char Peek() {
    Skip();
    return i_ < s_.size() ? s_[i_] : '\0';
  }
  void Expect(char c) {
    if (Peek() != c) Fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string Quoted() {
    const char q = Peek();
    if (q != '\'' && q != '"') Fail("expected a quoted string");
    const size_t end = s_.find(q, ++i_);
    if (end == std::string::npos) Fail("unterminated string");
    std::string out = s_.substr(i_, end - i_);
    i_ = end + 1;
    return out;
  }
  bool Bool() {
    Skip();
    if (s_.compare(i_, 4, "True") == 0) {
      i_ += 4;
      return true;
    }
    if (s_.compare(i_, 5, "False") == 0) {
      i_ += 5;
      return false;
    }
    Fail("expected True or False");
  }
  std::vector<size_t> Tuple() {
    std::vector<size_t> out;
    Expect('(');
    for (;;) {
      if (Peek() == ')') {
        ++i_;
        return out;
      }
      size_t v = 0;
      int digits = 0;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') {
        if (++digits > 15) Fail("shape entry too large");
        v = v * 10 + static_cast<size_t>(s_[i_++] - '0');
      }
      if (digits == 0) Fail("expected a shape entry");
      out.push_back(v);
      if (out.size() > 16) Fail("more than 16 dimensions");
      if (Peek() == ',')
        ++i_;
      else if (Peek() != ')')
        Fail("expected ',' or ')' in shape");
    }
  }

  const std::string& s_;
  const std::string& name_;
  size_t i_ = 0;
};

uint64_t ReadLe(const char* p, size_t n) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i)
    v |= static_cast<uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

}  // namespace

size_t NpyArray::size() const {
  size_t n = 1;
  for (size_t d : shape) n *= d;
  return n;
}

double NpyArray::AsDouble(size_t i) const {
  const char* p = data.data() + i * item_size;
  switch (kind) {
    case 'f':
      if (item_size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case 'c':
      return AsComplex(i).real();
    case 'b':
    case 'u':
      return static_cast<double>(ReadLe(p, item_size));
    case 'i':
      return static_cast<double>(AsInt64(i));
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

int64_t NpyArray::AsInt64(size_t i) const {
  const char* p = data.data() + i * item_size;
  const uint64_t raw = ReadLe(p, item_size);
  if (kind != 'i') return static_cast<int64_t>(raw);
  const int shift = static_cast<int>(64 - 8 * item_size);
  return static_cast<int64_t>(raw << shift) >> shift;  // sign-extend
}

std::complex<double> NpyArray::AsComplex(size_t i) const {
  const char* p = data.data() + i * item_size;
  if (kind == 'c') {
    if (item_size == 8) {
      float re, im;
      std::memcpy(&re, p, 4);
      std::memcpy(&im, p + 4, 4);
      return {re, im};
    }
    double re, im;
    std::memcpy(&re, p, 8);
    std::memcpy(&im, p + 8, 8);
    return {re, im};
  }
  return {AsDouble(i), 0.0};
}

std::string NpyArray::AsString(size_t i) const {
  const char* p = data.data() + i * item_size;
  std::string out;
  if (kind == 'S') {
    for (size_t k = 0; k < item_size && p[k] != '\0'; ++k) out += p[k];
  } else if (kind == 'U') {
    for (size_t k = 0; k + 4 <= item_size; k += 4) {
      const uint64_t cp = ReadLe(p + k, 4);
      if (cp == 0) break;
      out += cp < 0x80 ? static_cast<char>(cp) : '?';
    }
  }
  return out;
}

NpyArray ParseNpy(const std::string& bytes, const std::string& name) {
  static const char kMagic[] = "\x93NUMPY";
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) {
    throw InputError(name + ": not a .npy file (bad magic)");
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = ReadLe(bytes.data() + 8, 2);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw InputError(name + ": truncated .npy header");
    header_len = ReadLe(bytes.data() + 8, 4);
    header_start = 12;
  } else {
    throw InputError(name + ": unsupported .npy format version " + std::to_string(major));
  }
  if (header_start + header_len > bytes.size()) throw InputError(name + ": truncated .npy header");
  std::string header = bytes.substr(header_start, header_len);
  while (!header.empty() && (header.back() == '\n' || header.back() == ' ')) header.pop_back();

  std::string descr;
  bool fortran = false;
  NpyArray a;
  HeaderParser(header, name).Parse(&descr, &fortran, &a.shape);
  if (fortran) throw InputError(name + ": Fortran-order arrays are not supported");
  if (descr.size() < 2 || (descr[0] != '<' && descr[0] != '|' && descr[0] != '=')) {
    throw InputError(name + ": dtype '" + descr + "' is not little-endian or byte-order free");
  }
  a.kind = descr[1];
  size_t count = 0;
  for (size_t k = 2; k < descr.size(); ++k) {
    if (descr[k] < '0' || descr[k] > '9' || count > 100000) {
      throw InputError(name + ": unsupported dtype '" + descr + "'");
    }
    count = count * 10 + static_cast<size_t>(descr[k] - '0');
  }
  bool ok = count > 0;
  switch (a.kind) {
    case 'f':
      ok = count == 4 || count == 8;
      a.item_size = count;
      break;
    case 'c':
      ok = count == 8 || count == 16;
      a.item_size = count;
      break;
    case 'i':
    case 'u':
      ok = count == 1 || count == 2 || count == 4 || count == 8;
      a.item_size = count;
      break;
    case 'b':
      ok = count == 1;
      a.item_size = 1;
      break;
    case 'S':
      a.item_size = count;
      break;
    case 'U':
      a.item_size = 4 * count;
      break;
    default:
      ok = false;  // 'O' (pickled objects), 'V', 'M', ... refused
  }
  if (!ok) throw InputError(name + ": unsupported dtype '" + descr + "'");
  // Overflow-safe product of the shape times the item size.
  size_t expect = a.item_size;
  for (size_t d : a.shape) {
    if (d != 0 && expect > std::numeric_limits<size_t>::max() / d) {
      throw InputError(name + ": shape too large");
    }
    expect *= d;
  }
  const size_t data_start = header_start + header_len;
  if (bytes.size() - data_start != expect) {
    throw InputError(name + ": data holds " + std::to_string(bytes.size() - data_start) +
                     " bytes, the header's shape and dtype need " + std::to_string(expect));
  }
  a.data = bytes.substr(data_start);
  return a;
}

}  // namespace viwid::tool
