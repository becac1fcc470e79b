// AP map files: round trip, every kind of damage refused with the output left
// untouched, atomic replacement without leftovers.
#include "viwid/io/map_file.h"

#include <dirent.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "viwid/io/version.h"

namespace viwid::io {
namespace {

using google::protobuf::util::MessageDifferencer;

v1::MapFile SampleMap(int num_aps) {
  v1::MapFile m;
  m.set_saved_unix_ns(1700000000000000000);
  m.mutable_map()->set_frame_id("map");
  for (int i = 0; i < num_aps; ++i) {
    auto* ap = m.mutable_map()->add_aps();
    ap->set_ap_mac("aa:bb:cc:dd:ee:0" + std::to_string(i));
    ap->mutable_position()->set_x(1.0 + i);
    ap->mutable_position()->set_z(2.5);
    for (int k = 0; k < 9; ++k) ap->add_covariance(k % 4 == 0 ? 0.01 : 0.0);
    ap->set_observation_count(100 + i);
    ap->set_state(v1::AP_STATE_ACTIVE);
  }
  return m;
}

// A fresh directory per test, removed with everything in it.
class MapFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/viwid_map_test_XXXXXX";
    ASSERT_NE(mkdtemp(name), nullptr);
    dir_ = name;
  }
  void TearDown() override {
    for (const auto& f : Entries()) std::remove((dir_ + "/" + f).c_str());
    rmdir(dir_.c_str());
  }
  std::vector<std::string> Entries() const {
    std::vector<std::string> out;
    DIR* d = opendir(dir_.c_str());
    if (d == nullptr) return out;
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") out.push_back(n);
    }
    closedir(d);
    return out;
  }
  std::string dir_;
};

TEST_F(MapFileTest, RoundTripFillsVersionFields) {
  const std::string path = dir_ + "/ap_map.viwidmap";
  std::string error;
  ASSERT_TRUE(WriteMapFile(path, SampleMap(3), &error)) << error;
  v1::MapFile back;
  ASSERT_TRUE(ReadMapFile(path, &back, &error)) << error;
  EXPECT_EQ(back.format_version(), 1u);
  EXPECT_EQ(back.daemon_version(), Version());
  v1::MapFile expected = SampleMap(3);
  expected.set_format_version(1);
  expected.set_daemon_version(Version());
  EXPECT_TRUE(MessageDifferencer::Equals(back, expected));
  // The documented layout.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), kMapFileHeaderBytes);
  EXPECT_EQ(bytes.substr(0, 8), "VIWIDMAP");
  EXPECT_EQ(bytes[8], 1);
  uint64_t length = 0;
  for (int i = 7; i >= 0; --i) length = (length << 8) | static_cast<unsigned char>(bytes[16 + i]);
  EXPECT_EQ(bytes.size() - kMapFileHeaderBytes, length);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

TEST_F(MapFileTest, EmptyMapRoundTrips) {
  v1::MapFile back;
  std::string error;
  ASSERT_TRUE(DecodeMapFile(EncodeMapFile(v1::MapFile()), &back, &error)) << error;
  EXPECT_EQ(back.map().aps_size(), 0);
  EXPECT_GT(back.saved_unix_ns(), 0);
}

// Every single-byte change and every truncation of an encoded map is refused,
// and the output map keeps its previous content.
TEST_F(MapFileTest, AnyDamageIsRefusedAndOutputUntouched) {
  const std::string good = EncodeMapFile(SampleMap(2));
  v1::MapFile sentinel = SampleMap(1);
  sentinel.set_daemon_version("sentinel");
  std::string error;
  for (size_t cut = 0; cut < good.size(); ++cut) {
    v1::MapFile out = sentinel;
    EXPECT_FALSE(DecodeMapFile(good.substr(0, cut), &out, &error)) << "cut " << cut;
    EXPECT_TRUE(MessageDifferencer::Equals(out, sentinel)) << "cut " << cut;
  }
  for (size_t at = 0; at < good.size(); ++at) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    v1::MapFile out = sentinel;
    EXPECT_FALSE(DecodeMapFile(bad, &out, &error)) << "byte " << at;
    EXPECT_TRUE(MessageDifferencer::Equals(out, sentinel)) << "byte " << at;
  }
  v1::MapFile out = sentinel;
  EXPECT_FALSE(DecodeMapFile(good + "x", &out, &error));
  EXPECT_NE(error.find("does not match"), std::string::npos) << error;
}

TEST_F(MapFileTest, ErrorsSayWhatIsWrong) {
  v1::MapFile out;
  std::string error;
  std::string bytes = EncodeMapFile(SampleMap(1));
  std::string bad = bytes;
  bad[0] = 'X';
  EXPECT_FALSE(DecodeMapFile(bad, &out, &error));
  EXPECT_NE(error.find("magic"), std::string::npos) << error;
  bad = bytes;
  bad[8] = 2;
  EXPECT_FALSE(DecodeMapFile(bad, &out, &error));
  EXPECT_NE(error.find("version 2"), std::string::npos) << error;
  bad = bytes;
  bad[bad.size() - 1] ^= 0x40;
  EXPECT_FALSE(DecodeMapFile(bad, &out, &error));
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  EXPECT_FALSE(DecodeMapFile("VIWIDMAP", &out, &error));
  EXPECT_NE(error.find("too short"), std::string::npos) << error;

  // Checksummed but unusable content (a buggy writer): refused.
  v1::MapFile nan = SampleMap(1);
  nan.mutable_map()->mutable_aps(0)->mutable_position()->set_y(std::nan(""));
  EXPECT_FALSE(DecodeMapFile(EncodeMapFile(nan), &out, &error));
  EXPECT_NE(error.find("non-finite position"), std::string::npos) << error;
  v1::MapFile cov = SampleMap(1);
  cov.mutable_map()->mutable_aps(0)->add_covariance(1.0);
  EXPECT_FALSE(DecodeMapFile(EncodeMapFile(cov), &out, &error));
  EXPECT_NE(error.find("covariance"), std::string::npos) << error;
  v1::MapFile id = SampleMap(1);
  id.mutable_map()->mutable_aps(0)->clear_ap_mac();
  EXPECT_FALSE(DecodeMapFile(EncodeMapFile(id), &out, &error));
  EXPECT_NE(error.find("identifier"), std::string::npos) << error;
}

TEST_F(MapFileTest, CorruptFileOnDiskIsRefused) {
  const std::string path = dir_ + "/ap_map.viwidmap";
  std::string error;
  ASSERT_TRUE(WriteMapFile(path, SampleMap(2), &error)) << error;
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(30);
    f.put('\x7f');
  }
  v1::MapFile out;
  EXPECT_FALSE(ReadMapFile(path, &out, &error));
  EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
  EXPECT_EQ(out.map().aps_size(), 0);
  EXPECT_FALSE(ReadMapFile(dir_ + "/missing", &out, &error));
  EXPECT_NE(error.find("missing"), std::string::npos);
  EXPECT_FALSE(ReadMapFile(dir_, &out, &error));  // a directory
}

TEST_F(MapFileTest, AtomicReplaceLeavesNoTemporaryFile) {
  const std::string path = dir_ + "/ap_map.viwidmap";
  std::string error;
  for (int n = 1; n <= 5; ++n) {
    ASSERT_TRUE(WriteMapFile(path, SampleMap(n), &error)) << error;
    v1::MapFile back;
    ASSERT_TRUE(ReadMapFile(path, &back, &error)) << error;
    EXPECT_EQ(back.map().aps_size(), n);
    EXPECT_EQ(Entries(), std::vector<std::string>{"ap_map.viwidmap"});
  }
  // A failed write (directory missing) leaves nothing behind either.
  EXPECT_FALSE(WriteMapFile(dir_ + "/no/such/dir/m.viwidmap", SampleMap(1), &error));
  EXPECT_NE(error.find("temporary"), std::string::npos) << error;
  // Renaming onto a directory fails after the temporary was written: cleaned up.
  ASSERT_EQ(mkdir((dir_ + "/occupied").c_str(), 0755), 0);
  EXPECT_FALSE(WriteMapFile(dir_ + "/occupied", SampleMap(1), &error));
  EXPECT_NE(error.find("rename"), std::string::npos) << error;
  rmdir((dir_ + "/occupied").c_str());
  EXPECT_EQ(Entries(), std::vector<std::string>{"ap_map.viwidmap"});
}

}  // namespace
}  // namespace viwid::io
