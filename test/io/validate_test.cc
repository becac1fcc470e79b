// Each validator accepts a good message and rejects every kind of bad one with
// the documented reason (and names the field).
#include "viwid/io/validate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace viwid::io {
namespace {

constexpr int64_t kValidateT0 = INT64_C(1700000000000000000);  // 2023-11-14
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

v1::CsiPacket GoodCsi() {
  v1::CsiPacket m;
  m.set_timestamp_ns(kValidateT0);
  m.set_transmitter_mac("aa:bb:cc:dd:ee:ff");
  m.set_channel(42);
  m.set_bandwidth(v1::BANDWIDTH_80MHZ);
  m.set_num_rx(4);
  m.set_num_tx(1);
  m.set_subcarrier_table(v1::SUBCARRIER_TABLE_VHT80_DATA);
  for (uint32_t i = 0; i < 2 * kVht80DataTones * 4; ++i) m.add_csi(0.25f * (i % 7) - 0.5f);
  m.set_rssi_dbm(-50);
  for (int a = 0; a < 4; ++a) m.add_rssi_per_antenna_dbm(-50 - a);
  return m;
}

v1::Bearing GoodBearing() {
  v1::Bearing m;
  m.set_timestamp_ns(kValidateT0);
  m.set_ap_mac("aa:bb:cc:dd:ee:ff");
  m.set_azimuth_rad(1.0);
  m.set_sigma_rad(0.07);
  m.set_rssi_dbm(-55);
  m.set_quality(0.9);
  return m;
}

v1::Odometry GoodOdometry() {
  v1::Odometry m;
  m.set_timestamp_ns(kValidateT0);
  m.mutable_pose()->mutable_position()->set_x(3.0);
  auto* q = m.mutable_pose()->mutable_orientation();
  q->set_z(std::sin(0.25));
  q->set_w(std::cos(0.25));
  m.set_source(v1::ODOMETRY_SOURCE_VIO);
  for (int i = 0; i < 36; ++i) m.add_increment_covariance(i % 7 == 0 ? 1e-4 : 0.0);
  m.set_frame_id("odom");
  m.set_child_frame_id("base_link");
  return m;
}

template <class Msg>
struct Case {
  const char* name;
  std::function<void(Msg*)> mutate;
  Reason reason;
  std::string field;
};

template <class Msg>
void ExpectRejections(const Msg& good, Validation (*validate)(const Msg&, const ValidationLimits&),
                      const std::vector<Case<Msg>>& cases) {
  ASSERT_TRUE(validate(good, {}).ok()) << ToString(validate(good, {}).reason);
  for (const auto& c : cases) {
    Msg m = good;
    c.mutate(&m);
    const Validation v = validate(m, {});
    EXPECT_EQ(v.reason, c.reason) << c.name << ": got " << ToString(v.reason) << " (" << v.field
                                  << ")";
    EXPECT_EQ(v.field, c.field) << c.name;
  }
}

TEST(ValidateTest, ReasonNamesAreStableSnakeCaseAndUnique) {
  EXPECT_STREQ(ToString(Reason::kOk), "ok");
  EXPECT_STREQ(ToString(Reason::kNonFinite), "non_finite");
  EXPECT_STREQ(ToString(Reason::kNonUnitQuaternion), "non_unit_quaternion");
  EXPECT_STREQ(ToString(Reason::kBadCovariance), "bad_covariance");
  EXPECT_STREQ(ToString(Reason::kParseError), "parse_error");
  EXPECT_STREQ(ToString(Reason::kTooLarge), "too_large");
  std::set<std::string> names;
  for (Reason r : kAllReasons) {
    const std::string s = ToString(r);
    EXPECT_TRUE(names.insert(s).second) << s;
    for (char c : s) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << s;
  }
  EXPECT_STREQ(ToString(static_cast<Reason>(999)), "unknown_reason");
}

TEST(ValidateTest, TableSizes) {
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_VHT20_DATA, v1::BANDWIDTH_20MHZ), 52u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_VHT40_DATA, v1::BANDWIDTH_40MHZ), 108u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_VHT80_DATA, v1::BANDWIDTH_80MHZ), 234u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_FULL_FFT, v1::BANDWIDTH_20MHZ), 64u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_FULL_FFT, v1::BANDWIDTH_40MHZ), 128u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_FULL_FFT, v1::BANDWIDTH_80MHZ), 256u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_VHT80_DATA, v1::BANDWIDTH_20MHZ), 0u);
  EXPECT_EQ(StandardTableSize(v1::SUBCARRIER_TABLE_CUSTOM, v1::BANDWIDTH_80MHZ), 0u);
}

TEST(ValidateTest, Identifiers) {
  EXPECT_TRUE(IsValidIdentifier("aa:bb:cc:dd:ee:ff", 64));
  EXPECT_TRUE(IsValidIdentifier("AP 1", 64));
  EXPECT_TRUE(IsValidIdentifier(std::string(64, 'x'), 64));
  EXPECT_FALSE(IsValidIdentifier("", 64));
  EXPECT_FALSE(IsValidIdentifier(std::string(65, 'x'), 64));
  EXPECT_FALSE(IsValidIdentifier(" ap", 64));
  EXPECT_FALSE(IsValidIdentifier("ap ", 64));
  EXPECT_FALSE(IsValidIdentifier("a\nb", 64));
  EXPECT_FALSE(IsValidIdentifier("ap,1", 64));  // would break the CSV exports
  EXPECT_FALSE(IsValidIdentifier("caf\xc3\xa9", 64));
  EXPECT_FALSE(IsValidIdentifier(std::string("a\0b", 3), 64));
}

TEST(ValidateTest, CsiPacket) {
  using M = v1::CsiPacket;
  ExpectRejections<M>(
      GoodCsi(), ValidateCsiPacket,
      {
          {"no time", [](M* m) { m->clear_timestamp_ns(); }, Reason::kMissingField,
           "timestamp_ns"},
          {"negative time", [](M* m) { m->set_timestamp_ns(-5); }, Reason::kBadTimestamp,
           "timestamp_ns"},
          {"year 2200", [](M* m) { m->set_timestamp_ns(INT64_C(7258118400) * 1000000000); },
           Reason::kBadTimestamp, "timestamp_ns"},
          {"no mac", [](M* m) { m->clear_transmitter_mac(); }, Reason::kBadIdentifier,
           "transmitter_mac"},
          {"long mac", [](M* m) { m->set_transmitter_mac(std::string(65, 'a')); },
           Reason::kBadIdentifier, "transmitter_mac"},
          {"control char receiver", [](M* m) { m->set_receiver_id("rx\t0"); },
           Reason::kBadIdentifier, "receiver_id"},
          {"unspecified bw", [](M* m) { m->set_bandwidth(v1::BANDWIDTH_UNSPECIFIED); },
           Reason::kUnknownBandwidth, "bandwidth"},
          {"unknown bw value", [](M* m) { m->set_bandwidth(static_cast<v1::Bandwidth>(77)); },
           Reason::kUnknownBandwidth, "bandwidth"},
          {"unspecified table",
           [](M* m) { m->set_subcarrier_table(v1::SUBCARRIER_TABLE_UNSPECIFIED); },
           Reason::kUnknownSubcarrierTable, "subcarrier_table"},
          {"unknown table value",
           [](M* m) { m->set_subcarrier_table(static_cast<v1::SubcarrierTable>(99)); },
           Reason::kUnknownSubcarrierTable, "subcarrier_table"},
          {"nan frequency", [](M* m) { m->set_center_frequency_hz(kNan); }, Reason::kNonFinite,
           "center_frequency_hz"},
          {"negative frequency", [](M* m) { m->set_center_frequency_hz(-1); }, Reason::kOutOfRange,
           "center_frequency_hz"},
          {"channel 256", [](M* m) { m->set_channel(256); }, Reason::kOutOfRange, "channel"},
          {"no carrier", [](M* m) { m->set_channel(0); }, Reason::kMissingField,
           "center_frequency_hz"},
          {"zero rx", [](M* m) { m->set_num_rx(0); }, Reason::kBadDimensions, "num_rx"},
          {"17 rx", [](M* m) { m->set_num_rx(17); }, Reason::kBadDimensions, "num_rx"},
          {"zero tx", [](M* m) { m->set_num_tx(0); }, Reason::kBadDimensions, "num_tx"},
          {"9 tx", [](M* m) { m->set_num_tx(9); }, Reason::kBadDimensions, "num_tx"},
          {"table and indices", [](M* m) { m->add_subcarrier_indices(3); }, Reason::kBadDimensions,
           "subcarrier_indices"},
          {"vht80 at 20 MHz", [](M* m) { m->set_bandwidth(v1::BANDWIDTH_20MHZ); },
           Reason::kBandwidthMismatch, "subcarrier_table"},
          {"custom without indices",
           [](M* m) { m->set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM); },
           Reason::kBadDimensions, "subcarrier_indices"},
          {"custom index beyond fft",
           [](M* m) {
             m->set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
             m->set_bandwidth(v1::BANDWIDTH_20MHZ);
             for (int k = 0; k < 234; ++k) m->add_subcarrier_indices(k - 100);
           },
           Reason::kBandwidthMismatch, "subcarrier_indices"},
          {"custom repeated index",
           [](M* m) {
             m->set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
             for (int k = 0; k < 234; ++k) m->add_subcarrier_indices(k == 10 ? 9 : k - 117);
           },
           Reason::kBadSubcarrierIndices, "subcarrier_indices"},
          {"too many custom indices",
           [](M* m) {
             m->set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
             for (int k = 0; k < 513; ++k) m->add_subcarrier_indices(0);
           },
           Reason::kBadDimensions, "subcarrier_indices"},
          {"empty csi", [](M* m) { m->clear_csi(); }, Reason::kEmptyCsi, "csi"},
          {"short csi", [](M* m) { m->mutable_csi()->RemoveLast(); }, Reason::kBadDimensions,
           "csi"},
          {"csi for 2 tx", [](M* m) { m->set_num_tx(2); }, Reason::kBadDimensions, "csi"},
          {"nan csi", [](M* m) { m->set_csi(17, std::nanf("")); }, Reason::kNonFinite, "csi"},
          {"inf csi", [](M* m) { m->set_csi(0, INFINITY); }, Reason::kNonFinite, "csi"},
          {"zero csi",
           [](M* m) {
             for (float& v : *m->mutable_csi()) v = 0.0f;
           },
           Reason::kAllZeroCsi, "csi"},
          {"nan rssi", [](M* m) { m->set_rssi_dbm(kNan); }, Reason::kNonFinite, "rssi_dbm"},
          {"rssi 40 dBm", [](M* m) { m->set_rssi_dbm(40); }, Reason::kOutOfRange, "rssi_dbm"},
          {"rssi -200 dBm", [](M* m) { m->set_rssi_dbm(-200); }, Reason::kOutOfRange, "rssi_dbm"},
          {"per-antenna count", [](M* m) { m->add_rssi_per_antenna_dbm(-60); },
           Reason::kBadDimensions, "rssi_per_antenna_dbm"},
          {"per-antenna inf", [](M* m) { m->set_rssi_per_antenna_dbm(2, -kInf); },
           Reason::kNonFinite, "rssi_per_antenna_dbm"},
      });
}

TEST(ValidateTest, CsiPacketVariantsAccepted) {
  // FULL_FFT at 20 MHz, 1 rx x 2 tx, frequency instead of channel.
  v1::CsiPacket m = GoodCsi();
  m.set_bandwidth(v1::BANDWIDTH_20MHZ);
  m.set_subcarrier_table(v1::SUBCARRIER_TABLE_FULL_FFT);
  m.set_channel(0);
  m.set_center_frequency_hz(5.18e9);
  m.set_num_rx(1);
  m.set_num_tx(2);
  m.clear_rssi_per_antenna_dbm();
  m.clear_csi();
  for (int i = 0; i < 2 * 64 * 1 * 2; ++i) m.add_csi(i == 5 ? 1.0f : 0.0f);
  EXPECT_TRUE(ValidateCsiPacket(m).ok()) << ToString(ValidateCsiPacket(m).reason);
  // Custom indices: three tones at 40 MHz, including the +fft/2 alias bin.
  m.set_bandwidth(v1::BANDWIDTH_40MHZ);
  m.set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
  for (int k : {-64, 3, 64}) m.add_subcarrier_indices(k);
  m.clear_csi();
  for (int i = 0; i < 2 * 3 * 1 * 2; ++i) m.add_csi(0.5f);
  EXPECT_TRUE(ValidateCsiPacket(m).ok()) << ToString(ValidateCsiPacket(m).reason);
}

TEST(ValidateTest, Bearing) {
  using M = v1::Bearing;
  ExpectRejections<M>(
      GoodBearing(), ValidateBearing,
      {
          {"no time", [](M* m) { m->clear_timestamp_ns(); }, Reason::kMissingField,
           "timestamp_ns"},
          {"no mac", [](M* m) { m->clear_ap_mac(); }, Reason::kBadIdentifier, "ap_mac"},
          {"bad receiver", [](M* m) { m->set_receiver_id(std::string(100, 'r')); },
           Reason::kBadIdentifier, "receiver_id"},
          {"nan azimuth", [](M* m) { m->set_azimuth_rad(kNan); }, Reason::kNonFinite,
           "azimuth_rad"},
          {"inf azimuth", [](M* m) { m->set_azimuth_rad(kInf); }, Reason::kNonFinite,
           "azimuth_rad"},
          {"nan sigma", [](M* m) { m->set_sigma_rad(kNan); }, Reason::kNonFinite, "sigma_rad"},
          {"negative sigma", [](M* m) { m->set_sigma_rad(-0.1); }, Reason::kOutOfRange,
           "sigma_rad"},
          {"sigma pi", [](M* m) { m->set_sigma_rad(M_PI); }, Reason::kOutOfRange, "sigma_rad"},
          {"rssi", [](M* m) { m->set_rssi_dbm(31); }, Reason::kOutOfRange, "rssi_dbm"},
          {"nan quality", [](M* m) { m->set_quality(kNan); }, Reason::kNonFinite, "quality"},
          {"quality 1.5", [](M* m) { m->set_quality(1.5); }, Reason::kOutOfRange, "quality"},
      });
  // Unwrapped azimuths are the consumers' job; defaults (sigma 0 etc.) are fine.
  v1::Bearing m = GoodBearing();
  m.set_azimuth_rad(7.0);
  m.set_sigma_rad(0.0);
  m.set_quality(0.0);
  EXPECT_TRUE(ValidateBearing(m).ok());
}

TEST(ValidateTest, Odometry) {
  using M = v1::Odometry;
  ExpectRejections<M>(
      GoodOdometry(), ValidateOdometry,
      {
          {"no time", [](M* m) { m->clear_timestamp_ns(); }, Reason::kMissingField,
           "timestamp_ns"},
          {"no pose", [](M* m) { m->clear_pose(); }, Reason::kMissingField, "pose"},
          {"no orientation", [](M* m) { m->mutable_pose()->clear_orientation(); },
           Reason::kMissingField, "pose.orientation"},
          {"nan position", [](M* m) { m->mutable_pose()->mutable_position()->set_y(kNan); },
           Reason::kNonFinite, "pose.position"},
          {"far position", [](M* m) { m->mutable_pose()->mutable_position()->set_z(-2e6); },
           Reason::kOutOfRange, "pose.position"},
          {"nan quaternion", [](M* m) { m->mutable_pose()->mutable_orientation()->set_x(kNan); },
           Reason::kNonFinite, "pose.orientation"},
          {"zero quaternion", [](M* m) { m->mutable_pose()->mutable_orientation()->Clear(); },
           Reason::kNonUnitQuaternion, "pose.orientation"},
          {"norm 1.01",
           [](M* m) {
             auto* q = m->mutable_pose()->mutable_orientation();
             q->set_w(q->w() * 1.01);
             q->set_z(q->z() * 1.01);
           },
           Reason::kNonUnitQuaternion, "pose.orientation"},
          {"huge quaternion", [](M* m) { m->mutable_pose()->mutable_orientation()->set_w(1e300); },
           Reason::kNonUnitQuaternion, "pose.orientation"},
          {"covariance size 35", [](M* m) { m->mutable_increment_covariance()->RemoveLast(); },
           Reason::kBadCovariance, "increment_covariance"},
          {"covariance nan", [](M* m) { m->set_increment_covariance(7, kNan); },
           Reason::kBadCovariance, "increment_covariance"},
          {"covariance asymmetric", [](M* m) { m->set_increment_covariance(1, 5e-5); },
           Reason::kBadCovariance, "increment_covariance"},
          {"covariance negative variance", [](M* m) { m->set_increment_covariance(14, -1e-4); },
           Reason::kBadCovariance, "increment_covariance"},
          {"covariance indefinite",
           [](M* m) {
             // Diagonal positive, but the (0,1) block [[1, 2], [2, 1]] has eigenvalue -1.
             m->set_increment_covariance(0, 1.0);
             m->set_increment_covariance(7, 1.0);
             m->set_increment_covariance(1, 2.0);
             m->set_increment_covariance(6, 2.0);
           },
           Reason::kBadCovariance, "increment_covariance"},
          {"covariance zero",
           [](M* m) {
             for (double& v : *m->mutable_increment_covariance()) v = 0.0;
           },
           Reason::kBadCovariance, "increment_covariance"},
          {"unknown source", [](M* m) { m->set_source(static_cast<v1::OdometrySource>(42)); },
           Reason::kUnknownEnum, "source"},
          {"bad frame", [](M* m) { m->set_frame_id("odom\n"); }, Reason::kBadIdentifier,
           "frame_id"},
          {"bad child frame", [](M* m) { m->set_child_frame_id(std::string(65, 'b')); },
           Reason::kBadIdentifier, "child_frame_id"},
      });
}

TEST(ValidateTest, OdometryVariantsAccepted) {
  v1::Odometry m = GoodOdometry();
  m.clear_increment_covariance();
  m.clear_frame_id();
  m.set_source(v1::ODOMETRY_SOURCE_UNSPECIFIED);
  m.mutable_pose()->clear_position();  // absent position = origin
  EXPECT_TRUE(ValidateOdometry(m).ok());
  // Within the 1e-3 norm tolerance.
  m.mutable_pose()->mutable_orientation()->set_w(m.pose().orientation().w() + 5e-4);
  EXPECT_TRUE(ValidateOdometry(m).ok());
  // Singular but PSD (unobserved z and roll/pitch reported as 0).
  m = GoodOdometry();
  for (int i : {14, 21, 28}) m.set_increment_covariance(i, 0.0);
  EXPECT_TRUE(ValidateOdometry(m).ok());
}

// Logs that count from 0: time 0 is a time, and it survives the wire (the
// timestamps have explicit presence, so 0 is not "unset").
TEST(ValidateTest, TimeZeroIsValidAndDistinctFromAbsentOnTheWire) {
  v1::Envelope e;
  *e.mutable_odometry() = GoodOdometry();
  e.mutable_odometry()->set_timestamp_ns(0);
  v1::Envelope parsed;
  ASSERT_TRUE(parsed.ParseFromString(e.SerializeAsString()));
  EXPECT_TRUE(parsed.odometry().has_timestamp_ns());
  EXPECT_TRUE(ValidateEnvelope(parsed).ok()) << ToString(ValidateEnvelope(parsed).reason);
  parsed.mutable_odometry()->clear_timestamp_ns();
  ASSERT_TRUE(parsed.ParseFromString(parsed.SerializeAsString()));
  EXPECT_EQ(ValidateEnvelope(parsed).reason, Reason::kMissingField);

  v1::Bearing b = GoodBearing();
  b.set_timestamp_ns(0);
  EXPECT_TRUE(ValidateBearing(b).ok());
  b.set_timestamp_ns(-1);
  EXPECT_EQ(ValidateBearing(b).reason, Reason::kBadTimestamp);
  v1::CsiPacket c = GoodCsi();
  c.set_timestamp_ns(0);
  EXPECT_TRUE(ValidateCsiPacket(c).ok());
}

TEST(ValidateTest, EnvelopeDispatchesAndRefusesOutputs) {
  v1::Envelope e;
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kMissingField);
  EXPECT_STREQ(PayloadKind(e), "envelope");

  *e.mutable_csi() = GoodCsi();
  EXPECT_TRUE(ValidateEnvelope(e).ok());
  EXPECT_STREQ(PayloadKind(e), "csi");
  e.mutable_csi()->clear_csi();
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kEmptyCsi);

  *e.mutable_bearing() = GoodBearing();
  EXPECT_TRUE(ValidateEnvelope(e).ok());
  EXPECT_STREQ(PayloadKind(e), "bearing");
  e.mutable_bearing()->set_azimuth_rad(kNan);
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kNonFinite);

  *e.mutable_odometry() = GoodOdometry();
  EXPECT_TRUE(ValidateEnvelope(e).ok());
  EXPECT_STREQ(PayloadKind(e), "odometry");
  e.mutable_odometry()->clear_pose();
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kMissingField);

  e.mutable_pose();
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kOutputPayload);
  EXPECT_STREQ(PayloadKind(e), "pose");
  e.mutable_map_to_odom();
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kOutputPayload);
  EXPECT_STREQ(PayloadKind(e), "map_to_odom");
  e.mutable_ap_map();
  EXPECT_EQ(ValidateEnvelope(e).reason, Reason::kOutputPayload);
  EXPECT_STREQ(PayloadKind(e), "ap_map");
}

TEST(ValidateTest, LimitsCanBeTightened) {
  ValidationLimits limits;
  limits.max_rx = 2;
  EXPECT_EQ(ValidateCsiPacket(GoodCsi(), limits).reason, Reason::kBadDimensions);
  limits = {};
  limits.quaternion_norm_tolerance = 0.0;
  v1::Odometry m = GoodOdometry();
  m.mutable_pose()->mutable_orientation()->set_w(m.pose().orientation().w() + 1e-6);
  EXPECT_EQ(ValidateOdometry(m, limits).reason, Reason::kNonUnitQuaternion);
}

TEST(ValidateTest, ParseEnvelope) {
  v1::Envelope in;
  *in.mutable_bearing() = GoodBearing();
  const std::string bytes = in.SerializeAsString();
  v1::Envelope out;
  EXPECT_EQ(ParseEnvelope(bytes.data(), bytes.size(), 1024, &out), Reason::kOk);
  EXPECT_EQ(out.bearing().ap_mac(), "aa:bb:cc:dd:ee:ff");
  EXPECT_EQ(ParseEnvelope(bytes.data(), bytes.size(), bytes.size() - 1, &out), Reason::kTooLarge);
  EXPECT_FALSE(out.has_bearing());  // nothing half-parsed is left behind
  const std::string garbage = "\xff\xff\xff\xff\xff";
  EXPECT_EQ(ParseEnvelope(garbage.data(), garbage.size(), 1024, &out), Reason::kParseError);
  EXPECT_EQ(ParseEnvelope(bytes.data(), bytes.size() - 3, 1024, &out), Reason::kParseError);
  EXPECT_EQ(ParseEnvelope(nullptr, 0, 1024, &out), Reason::kOk);   // empty envelope: the
  EXPECT_EQ(ValidateEnvelope(out).reason, Reason::kMissingField);  // validator refuses it
}

}  // namespace
}  // namespace viwid::io
