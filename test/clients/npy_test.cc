// The strict .npy parser and the .npz reader.
#include "viwid/tool/npy.h"

#include <gtest/gtest.h>

#include <complex>
#include <cstdio>

#include "npy_test_util.h"
#include "viwid/tool/errors.h"

namespace viwid::tool {
namespace {

using testing::Bytes;
using testing::MakeNpy;

std::string NpyErrorOf(const std::string& bytes) {
  try {
    ParseNpy(bytes, "H.npy");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Npy, ParsesComplexFourDimensionalArrays) {
  std::vector<std::complex<float>> h;
  for (int i = 0; i < 2 * 3 * 4 * 1; ++i) h.emplace_back(float(i), float(-i));
  const NpyArray a = ParseNpy(MakeNpy("<c8", {2, 3, 4, 1}, Bytes(h)), "H.npy");
  EXPECT_EQ(a.kind, 'c');
  ASSERT_EQ(a.shape, (std::vector<size_t>{2, 3, 4, 1}));
  EXPECT_EQ(a.size(), 24u);
  EXPECT_EQ(a.AsComplex(13), std::complex<double>(13, -13));
}

TEST(Npy, ParsesNumericAndStringKinds) {
  const NpyArray f = ParseNpy(MakeNpy("<f8", {3}, Bytes(std::vector<double>{1.5, -2, 3})), "t");
  EXPECT_DOUBLE_EQ(f.AsDouble(1), -2.0);
  const NpyArray i = ParseNpy(MakeNpy("<i2", {2}, Bytes(std::vector<int16_t>{-7, 300})), "i");
  EXPECT_DOUBLE_EQ(i.AsDouble(0), -7.0);
  EXPECT_DOUBLE_EQ(i.AsDouble(1), 300.0);
  const NpyArray s = ParseNpy(MakeNpy("|S5", {2}, std::string("ab\0\0\0hello", 10)), "s");
  EXPECT_EQ(s.AsString(0), "ab");
  EXPECT_EQ(s.AsString(1), "hello");
  const NpyArray u = ParseNpy(MakeNpy("<U2", {1}, Bytes(std::vector<uint32_t>{'h', 'i'})), "u");
  EXPECT_EQ(u.AsString(0), "hi");
  const NpyArray scalar = ParseNpy(MakeNpy("<f4", {}, Bytes(std::vector<float>{2.5f})), "x");
  EXPECT_EQ(scalar.size(), 1u);
  EXPECT_FLOAT_EQ(static_cast<float>(scalar.AsDouble(0)), 2.5f);
}

TEST(Npy, RefusesWhatItCannotTrust) {
  const std::string data = Bytes(std::vector<double>{1, 2, 3});
  EXPECT_NE(NpyErrorOf("not numpy at all").find("bad magic"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy("<f8", {4}, data)).find("need 32"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy("|O", {3}, data)).find("unsupported dtype"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy(">f8", {3}, data)).find("little-endian"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy("<f8", {3}, data, true)).find("Fortran"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy("<f8", {3}, data).substr(0, 12)).find("truncated"), std::string::npos);
  std::string bad_header = MakeNpy("<f8", {3}, data);
  bad_header.replace(bad_header.find("'shape'"), 7, "'shope'");
  EXPECT_NE(NpyErrorOf(bad_header).find("unknown header key"), std::string::npos);
  EXPECT_NE(NpyErrorOf(MakeNpy("<f8", {100000000000000, 100000000000000}, data)).find("too large"),
            std::string::npos);
}

TEST(Npz, ReadsEveryNpyMember) {
  const std::string path = ::testing::TempDir() + "/t.npz";
  testing::WriteNpz(path, {{"t", MakeNpy("<f8", {2}, Bytes(std::vector<double>{1, 2}))},
                           {"rssi", MakeNpy("<f8", {2}, Bytes(std::vector<double>{-40, -41}))}});
  const auto m = ReadNpz(path);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m.at("rssi").AsDouble(1), -41.0);
  std::remove(path.c_str());
  EXPECT_THROW(ReadNpz(path), InputError);  // gone
  const std::string junk = ::testing::TempDir() + "/junk.npz";
  FILE* f = std::fopen(junk.c_str(), "w");
  std::fputs("this is not a zip archive", f);
  std::fclose(f);
  EXPECT_THROW(ReadNpz(junk), InputError);
  std::remove(junk.c_str());
}

}  // namespace
}  // namespace viwid::tool
