// `viwid import`: each format into one recording, malformed lines named by
// line number, unsorted input sorted and reported, bad CSI packets skipped,
// front/back ambiguous bearings, and logs in any time base >= 0 (0 included)
// kept in that time base through `viwid run` and `viwid eval`.
#include <gtest/gtest.h>

#include <complex>
#include <limits>

#include "npy_test_util.h"
#include "tool_runner.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/recording.h"
#include "viwid/io/validate.h"
#include "viwid/tool/errors.h"
#include "viwid/tool/importer.h"
#include "viwid/tool/text.h"
#include "viwid/tool/tum.h"

namespace viwid::tool {
namespace {

using testing::Bytes;
using testing::MakeNpy;
using testing::Viwid;

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/viwid_import_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    ASSERT_EQ(std::system(("rm -rf '" + dir_ + "' && mkdir -p '" + dir_ + "'").c_str()), 0);
  }
  std::string Path(const std::string& f) const { return dir_ + "/" + f; }
  void Write(const std::string& f, const std::string& text) { WriteFileText(Path(f), text); }

  // 3 packets of a 4-antenna, 1-stream capture on 52 tones; packet 1 is
  // all zeros (as real captures sometimes hold) and the times are unsorted.
  void WriteNpz(const std::string& f, bool with_meta = true) {
    const size_t p = 3, n = 52, m = 4;
    std::vector<std::complex<float>> h(p * n * m);
    for (size_t i = 0; i < h.size(); ++i) {
      const bool zero_packet = i / (n * m) == 1;
      h[i] = zero_packet ? 0.0f : std::complex<float>(std::cos(0.1f * i), std::sin(0.1f * i));
    }
    std::map<std::string, std::string> members = {
        {"H", MakeNpy("<c8", {p, n, m, 1}, Bytes(h))},
        {"rssi", MakeNpy("<f8", {p}, Bytes(std::vector<double>{-50, -51, -52}))},
        {"t", MakeNpy("<f8", {p}, Bytes(std::vector<double>{100.30, 100.10, 100.20}))}};
    if (with_meta) {
      members["mac"] = MakeNpy("|S17", {}, "aa:bb:cc:dd:ee:01");
      members["chan"] = MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}));
    }
    testing::WriteNpz(Path(f), members);
  }

  std::vector<v1::Envelope> ReadBack(const std::string& f) {
    v1::RecordingHeader header;
    std::vector<v1::Envelope> envelopes;
    io::RecordingError error;
    EXPECT_TRUE(io::ReadRecording(Path(f), &header, &envelopes, &error)) << error.message;
    return envelopes;
  }

  std::string dir_;
};

constexpr char kTum[] =
    "# t x y z qx qy qz qw\n"
    "100.0 0 0 0 0 0 0 1\n"
    "100.2 0.2 0 0 0 0 0 1\n"
    "100.1 0.1 0 0 0 0 0 1\n"  // out of order
    "100.3 0.3 0 0 0 0 0 1\n";
constexpr char kBearings[] =
    "t,ap_id,bearing_rad,rssi_dbm\n"
    "100.25,ap-1,0.5,-48\n"
    "100.05,ap-2,-1.0,-60\n";

TEST_F(ImportTest, AllThreeFormatsMergeIntoOneTimeOrderedRecording) {
  Write("o.tum", kTum);
  Write("b.csv", kBearings);
  WriteNpz("c.npz");
  ASSERT_EQ(Viwid({"import", "--odometry", Path("o.tum"), "--bearings", Path("b.csv"), "--csi",
                   Path("c.npz"), "--output", Path("r.viwidrec"), "--odometry-source", "wheel"}),
            0);
  const auto env = ReadBack("r.viwidrec");
  ASSERT_EQ(env.size(), 4u + 2u + 2u);  // the all-zero packet is skipped
  int64_t last = 0;
  size_t odo = 0, brg = 0, csi = 0;
  for (const v1::Envelope& e : env) {
    EXPECT_TRUE(io::ValidateEnvelope(e).ok());
    const int64_t t = e.has_odometry()  ? e.odometry().timestamp_ns()
                      : e.has_bearing() ? e.bearing().timestamp_ns()
                                        : e.csi().timestamp_ns();
    EXPECT_GE(t, last);
    last = t;
    if (e.has_odometry()) {
      EXPECT_EQ(e.odometry().source(), v1::ODOMETRY_SOURCE_WHEEL);
      EXPECT_NEAR(e.odometry().pose().position().x(), 0.1 * odo, 1e-12);
      ++odo;
    } else if (e.has_bearing()) {
      ++brg;
    } else {
      ++csi;
      EXPECT_EQ(e.csi().transmitter_mac(), "aa:bb:cc:dd:ee:01");
      EXPECT_EQ(e.csi().channel(), 36u);
      EXPECT_EQ(e.csi().bandwidth(), v1::BANDWIDTH_20MHZ);
      EXPECT_EQ(e.csi().subcarrier_table(), v1::SUBCARRIER_TABLE_VHT20_DATA);
      EXPECT_EQ(e.csi().num_rx(), 4u);
      EXPECT_EQ(e.csi().csi_size(), 2 * 52 * 4);
    }
  }
  EXPECT_EQ(odo, 4u);
  EXPECT_EQ(brg, 2u);
  EXPECT_EQ(csi, 2u);
  EXPECT_EQ(env.front().bearing().ap_mac(), "");  // the first is odometry at 100.0
  EXPECT_EQ(env[1].bearing().ap_mac(), "ap-2");   // 100.05
}

// Integer `t` (ns) in Unix time, as the rosbag import writes it: exact to the
// nanosecond (a double holds such values only to 256 ns).
TEST_F(ImportTest, IntegerNanosecondTimesInUnixTimeStayExact) {
  const size_t p = 2, n = 52, m = 4;
  std::vector<std::complex<float>> h(p * n * m, std::complex<float>(1.0f, 0.5f));
  const std::vector<int64_t> t = {1700000000123456789, 1700000000123456791};
  testing::WriteNpz(Path("ns.npz"),
                    {{"H", MakeNpy("<c8", {p, n, m}, Bytes(h))},
                     {"rssi", MakeNpy("<f8", {p}, Bytes(std::vector<double>{-50, -51}))},
                     {"t", MakeNpy("<i8", {p}, Bytes(t))},
                     {"chan", MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}))}});
  const std::vector<v1::CsiPacket> packets = ReadNpzCsi(Path("ns.npz"), NpzCsiOptions{}, nullptr);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(packets[0].timestamp_ns(), t[0]);
  EXPECT_EQ(packets[1].timestamp_ns(), t[1]);
}

TEST_F(ImportTest, ReportsUnsortedInputAndSkippedPackets) {
  Write("o.tum", kTum);
  Write("b.csv", "t,ap_id,bearing_rad,rssi_dbm\n100.25,a,0.5,-48\n100.05,a,-1.0,-60\n");
  WriteNpz("c.npz");
  ImportOptions o;
  o.odometry_tum = Path("o.tum");
  o.bearings_csv = Path("b.csv");
  o.csi_npz = {Path("c.npz")};
  o.output = Path("r.viwidrec");
  const ImportReport r = Import(o);
  EXPECT_EQ(r.odometry, 4u);
  EXPECT_EQ(r.csi, 2u);
  std::string all;
  for (const std::string& w : r.warnings) all += w + "\n";
  EXPECT_NE(all.find("o.tum: 1 line(s) out of time order (first at line 4)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("b.csv: 1 row(s) out of time order (first at line 3)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("c.npz: 1 packet(s) out of time order"), std::string::npos) << all;
  EXPECT_NE(all.find("1 packet(s) refused by the input checks"), std::string::npos) << all;
  EXPECT_NE(all.find("all_zero"), std::string::npos) << all;
}

TEST_F(ImportTest, MalformedLinesStopTheImportNamingTheLine) {
  Write("bad.tum", "100.0 0 0 0 0 0 0 1\n100.1 0 0 0 0 0 1\n");
  Write("good.tum", kTum);
  Write("bad.csv", "t,ap_id,bearing_rad,rssi_dbm\n100.1,a,0.5,-48\n100.2,a,x,-48\n");
  ImportOptions o;
  o.output = Path("r.viwidrec");
  o.odometry_tum = Path("bad.tum");
  try {
    Import(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              Path("bad.tum") + ":2: expected 8 fields 't x y z qx qy qz qw', got 7");
  }
  o.odometry_tum = Path("good.tum");
  o.bearings_csv = Path("bad.csv");
  try {
    Import(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(Path("bad.csv") + ":3: bearing_rad 'x'", 0), 0u)
        << e.what();
  }
  // From the command line: exit status 1 (and the message on stderr).
  EXPECT_EQ(Viwid({"import", "--odometry", Path("bad.tum"), "--output", Path("r.viwidrec")}), 1);
  EXPECT_EQ(Viwid({"import", "--output", Path("r.viwidrec")}), 2);  // usage
}

TEST_F(ImportTest, CsiArchivesAreCheckedStrictly) {
  Write("o.tum", kTum);
  ImportOptions o;
  o.odometry_tum = Path("o.tum");
  o.output = Path("r.viwidrec");
  // No channel in the file nor on the command line.
  WriteNpz("nochan.npz", false);
  o.csi_npz = {Path("nochan.npz")};
  EXPECT_THROW(Import(o), InputError);
  o.csi.channel = 36;
  o.csi.ap_id = "given-id";
  EXPECT_NO_THROW(Import(o));
  EXPECT_EQ(ReadBack("r.viwidrec").back().csi().transmitter_mac(), "given-id");
  // H of the wrong kind and shape; t missing.
  testing::WriteNpz(Path("bad.npz"),
                    {{"H", MakeNpy("<f8", {2, 52}, Bytes(std::vector<double>(104, 1.0)))},
                     {"rssi", MakeNpy("<f8", {2}, Bytes(std::vector<double>{-50, -50}))}});
  o.csi_npz = {Path("bad.npz")};
  try {
    Import(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no array 't'"), std::string::npos) << e.what();
  }
}

TEST_F(ImportTest, CsiValuesThatDoNotFitAreErrorsNotCasts) {
  Write("o.tum", kTum);
  ImportOptions o;
  o.odometry_tum = Path("o.tum");
  o.output = Path("r.viwidrec");
  const size_t n = 52, m = 4;
  const std::vector<std::complex<float>> h(n * m, {1.0f, 0.5f});
  auto expect_error = [&](std::map<std::string, std::string> members, const std::string& what) {
    members.emplace("H", MakeNpy("<c8", {1, n, m, 1}, Bytes(h)));
    members.emplace("rssi", MakeNpy("<f8", {1}, Bytes(std::vector<double>{-50})));
    members.emplace("t", MakeNpy("<f8", {1}, Bytes(std::vector<double>{100.2})));
    testing::WriteNpz(Path("x.npz"), members);
    o.csi_npz = {Path("x.npz")};
    try {
      Import(o);
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_error({{"chan", MakeNpy("<f8", {}, Bytes(std::vector<double>{nan}))}}, "chan is not");
  expect_error({{"chan", MakeNpy("<f8", {}, Bytes(std::vector<double>{36.5}))}}, "chan is not");
  expect_error({{"chan", MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}))},
                {"bw", MakeNpy("<f8", {}, Bytes(std::vector<double>{1e300}))}},
               "bw is not");
  expect_error({{"chan", MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}))},
                {"t", MakeNpy("<f8", {1}, Bytes(std::vector<double>{1e300}))}},
               "int64 ns range");
  expect_error({{"chan", MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}))},
                {"t", MakeNpy("<u8", {1}, Bytes(std::vector<uint64_t>{UINT64_MAX}))}},
               "int64 ns range");
  // More antennas than any packet may carry: refused up front.
  const std::vector<std::complex<float>> wide(n * 20, {1.0f, 0.0f});
  expect_error({{"chan", MakeNpy("<i8", {}, Bytes(std::vector<int64_t>{36}))},
                {"H", MakeNpy("<c8", {1, n, 20, 1}, Bytes(wide))}},
               "20 rx");
}

TEST_F(ImportTest, FrontBackAmbiguityReachesTheEstimatorsInput) {
  Write("o.tum", kTum);
  Write("b.csv",
        "t,ap_id,bearing_rad,rssi_dbm,front_back_ambiguous\n"
        "100.05,ap-2,-1.0,-60,0\n"
        "100.25,ap-1,0.5,-48,1\n");
  ASSERT_EQ(Viwid({"import", "--odometry", Path("o.tum"), "--bearings", Path("b.csv"),
                   "--output", Path("r.viwidrec")}),
            0);
  // The recording carries it, and the daemon's translation (what `viwid run`
  // and viwidd hand the estimator) keeps it.
  size_t bearings = 0;
  for (const v1::Envelope& e : ReadBack("r.viwidrec")) {
    if (!e.has_bearing()) continue;
    ++bearings;
    const bool expected = e.bearing().ap_mac() == "ap-1";
    EXPECT_EQ(e.bearing().front_back_ambiguous(), expected) << e.bearing().ap_mac();
    EXPECT_EQ(daemon::ToBearingMeasurement(e.bearing()).front_back_ambiguous, expected);
  }
  EXPECT_EQ(bearings, 2u);

  // --front-back-ambiguous: the whole file, whatever the column says.
  ASSERT_EQ(Viwid({"import", "--odometry", Path("o.tum"), "--bearings", Path("b.csv"),
                   "--front-back-ambiguous", "--output", Path("all.viwidrec")}),
            0);
  bearings = 0;
  for (const v1::Envelope& e : ReadBack("all.viwidrec")) {
    if (!e.has_bearing()) continue;
    ++bearings;
    EXPECT_TRUE(daemon::ToBearingMeasurement(e.bearing()).front_back_ambiguous);
  }
  EXPECT_EQ(bearings, 2u);
  EXPECT_EQ(Viwid({"import", "--odometry", Path("o.tum"), "--front-back-ambiguous", "--output",
                   Path("x.viwidrec")}),
            2);  // usage: nothing to mark
}

// A log's own time base (counting from 0, or Unix time) goes through import,
// run and eval untouched: the estimate has one pose per odometry line, the
// first included, at the input's times, and lines up with the input's files.
TEST_F(ImportTest, LogsThatStartAtZeroOrUnixTimeKeepTheirTimeBase) {
  for (const int64_t t0_s : {INT64_C(0), INT64_C(1000000000)}) {
    SCOPED_TRACE(t0_s);
    const int n = 30;  // 3 s at 10 Hz along x
    std::string tum, csv = "t,ap_id,bearing_rad,rssi_dbm\n";
    Trajectory truth;
    for (int i = 0; i < n; ++i) {
      const int64_t t_ns = t0_s * 1000000000 + int64_t{i} * 100000000;
      tum += FormatNsAsSeconds(t_ns) + " " + std::to_string(0.1 * i) + " 0 0 0 0 0 1\n";
      csv += FormatNsAsSeconds(t_ns) + ",ap-1," + std::to_string(0.5 + 0.01 * i) + ",-50\n";
      truth.push_back({t_ns, Eigen::Isometry3d(Eigen::Translation3d(0.1 * i, 0, 0))});
    }
    Write("o.tum", tum);
    Write("b.csv", csv);
    ASSERT_EQ(Viwid({"import", "--odometry", Path("o.tum"), "--bearings", Path("b.csv"),
                     "--output", Path("r.viwidrec")}),
              0);
    const auto env = ReadBack("r.viwidrec");
    ASSERT_EQ(env.size(), 2u * n);
    EXPECT_EQ(env.front().odometry().timestamp_ns(), truth.front().t_ns);
    for (const v1::Envelope& e : env) EXPECT_TRUE(io::ValidateEnvelope(e).ok());

    ASSERT_EQ(Viwid({"run", Path("r.viwidrec"), "--output", Path("est.tum")}), 0);
    const Trajectory est = ReadTum(Path("est.tum"));
    ASSERT_EQ(est.size(), truth.size());  // no first sample lost
    for (size_t i = 0; i < est.size(); ++i) EXPECT_EQ(est[i].t_ns, truth[i].t_ns) << i;

    ASSERT_EQ(Viwid({"eval", "--groundtruth", Path("o.tum"), "--estimate", Path("est.tum"),
                     "--json", Path("eval.json")}),
              0);
    const std::string json = ReadFileText(Path("eval.json"));
    EXPECT_NE(json.find("\"matched\":" + std::to_string(n) + ","), std::string::npos) << json;
  }
}

TEST_F(ImportTest, NegativeTimesAreRefusedNamingTheLine) {
  Write("neg.tum", "-0.5 0 0 0 0 0 0 1\n0.0 0.1 0 0 0 0 0 1\n");
  Write("o.tum", "0 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0 1\n");
  Write("neg.csv", "t,ap_id,bearing_rad,rssi_dbm\n0.05,a,0.5,-48\n-1e-3,a,0.5,-48\n");
  const std::string reason =
      "is negative: sensor times must be >= 0 (shift the log's clock to start at 0 or later)";
  auto error_of = [&](const std::string& odometry, const std::string& bearings) -> std::string {
    ImportOptions o;
    o.output = Path("r.viwidrec");
    o.odometry_tum = Path(odometry);
    if (!bearings.empty()) o.bearings_csv = Path(bearings);
    try {
      Import(o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error_of("neg.tum", ""), Path("neg.tum") + ":1: time '-0.5' " + reason);
  EXPECT_EQ(error_of("o.tum", "neg.csv"), Path("neg.csv") + ":3: time '-1e-3' " + reason);
  EXPECT_EQ(Viwid({"import", "--odometry", Path("neg.tum"), "--output", Path("r.viwidrec")}), 1);
}

}  // namespace
}  // namespace viwid::tool
