// Recordings: write -> read, interoperability with plain delimited streams,
// and damage: truncation at every byte, a flipped byte at every offset,
// checksum, oversized and malformed lengths, foreign files.
#include "viwid/io/recording.h"

#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace viwid::io {
namespace {

using google::protobuf::util::MessageDifferencer;

constexpr int64_t kT0 = INT64_C(1700000000000000000);

// One small envelope of every payload type, so the damage tests cover them all.
std::vector<v1::Envelope> SampleEnvelopes() {
  std::vector<v1::Envelope> out;
  v1::Envelope e;
  auto* csi = e.mutable_csi();
  csi->set_timestamp_ns(kT0);
  csi->set_transmitter_mac("aa:bb:cc:dd:ee:01");
  csi->set_bandwidth(v1::BANDWIDTH_20MHZ);
  csi->set_channel(36);
  csi->set_num_rx(2);
  csi->set_num_tx(1);
  csi->set_subcarrier_table(v1::SUBCARRIER_TABLE_CUSTOM);
  for (int k : {-2, 5}) csi->add_subcarrier_indices(k);
  for (int i = 0; i < 8; ++i) csi->add_csi(0.5f * i - 1.0f);
  csi->set_rssi_dbm(-48);
  csi->set_sequence(7);
  out.push_back(e);

  e.Clear();
  auto* b = e.mutable_bearing();
  b->set_timestamp_ns(kT0 + 1000);
  b->set_ap_mac("aa:bb:cc:dd:ee:02");
  b->set_azimuth_rad(-2.5);
  b->set_quality(0.75);
  out.push_back(e);

  e.Clear();
  auto* o = e.mutable_odometry();
  o->set_timestamp_ns(kT0 + 2000);
  o->mutable_pose()->mutable_position()->set_x(1.5);
  o->mutable_pose()->mutable_orientation()->set_w(1.0);
  o->set_source(v1::ODOMETRY_SOURCE_WHEEL);
  out.push_back(e);

  e.Clear();
  auto* p = e.mutable_pose();
  p->set_timestamp_ns(kT0 + 2000);
  p->mutable_pose()->mutable_orientation()->set_w(1.0);
  p->set_flags(v1::POSE_FLAG_INITIALIZED);
  out.push_back(e);

  e.Clear();
  e.mutable_map_to_odom()->set_timestamp_ns(kT0 + 3000);
  e.mutable_map_to_odom()->mutable_transform()->mutable_position()->set_y(-0.25);
  out.push_back(e);

  e.Clear();
  auto* ap = e.mutable_ap_map()->add_aps();
  ap->set_ap_mac("aa:bb:cc:dd:ee:02");
  ap->mutable_position()->set_z(2.5);
  ap->set_state(v1::AP_STATE_ACTIVE);
  out.push_back(e);
  return out;
}

v1::RecordingHeader SampleHeader() {
  v1::RecordingHeader h;
  h.set_producer("recording_test");
  h.set_start_time_ns(kT0);
  h.set_created_unix_ns(1);
  (*h.mutable_metadata())["scenario"] = "unit";
  return h;
}

// A recording in memory and the offset where each record starts (the last
// entry is the file size).
struct Sample {
  std::string bytes;
  std::vector<uint64_t> starts;
};

Sample MakeSample(const std::vector<v1::Envelope>& envelopes) {
  std::ostringstream out;
  RecordingWriter w;
  std::string error;
  EXPECT_TRUE(w.Open(&out, SampleHeader(), &error)) << error;
  Sample s;
  s.starts.push_back(w.bytes_written());
  for (const auto& e : envelopes) {
    EXPECT_TRUE(w.Append(e, &error)) << error;
    s.starts.push_back(w.bytes_written());
  }
  EXPECT_TRUE(w.Close(&error)) << error;
  s.bytes = out.str();
  EXPECT_EQ(s.bytes.size(), s.starts.back());
  return s;
}

struct ReadResult {
  bool opened = false;
  std::vector<v1::Envelope> envelopes;
  RecordingError error;
};

ReadResult ReadBytes(const std::string& bytes, RecordingLimits limits = {}) {
  std::istringstream in(bytes);
  RecordingReader reader(limits);
  ReadResult r;
  r.opened = reader.Open(&in);
  v1::Envelope e;
  while (reader.Next(&e)) r.envelopes.push_back(e);
  r.error = reader.error();
  return r;
}

std::string TempPath(const char* tag) {
  return "/tmp/viwid_recording_test_" + std::to_string(getpid()) + "_" + tag + ".viwidrec";
}

bool SameEnvelopes(const std::vector<v1::Envelope>& a, const std::vector<v1::Envelope>& b,
                   size_t n) {
  if (a.size() < n || b.size() < n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (!MessageDifferencer::Equals(a[i], b[i])) return false;
  }
  return true;
}

TEST(RecordingTest, FileRoundTrip) {
  const auto envelopes = SampleEnvelopes();
  const std::string path = TempPath("roundtrip");
  {
    RecordingWriter w;
    std::string error;
    ASSERT_TRUE(w.Open(path, SampleHeader(), &error)) << error;
    for (const auto& e : envelopes) ASSERT_TRUE(w.Append(e, &error)) << error;
    // Raw bytes from a socket go in unchanged.
    ASSERT_TRUE(w.AppendSerialized(envelopes[1].SerializeAsString(), &error)) << error;
    EXPECT_EQ(w.records_written(), envelopes.size() + 1);
    ASSERT_TRUE(w.Close(&error)) << error;
    EXPECT_TRUE(w.Close(&error));  // twice is fine
    EXPECT_FALSE(w.Append(envelopes[0], &error));
    EXPECT_NE(error.find("not open"), std::string::npos);
  }
  v1::RecordingHeader header;
  std::vector<v1::Envelope> back;
  RecordingError error;
  ASSERT_TRUE(ReadRecording(path, &header, &back, &error)) << error.message;
  EXPECT_EQ(header.magic(), "viwid-recording");
  EXPECT_EQ(header.format_version(), 1u);
  EXPECT_EQ(header.producer(), "recording_test");
  EXPECT_EQ(header.metadata().at("scenario"), "unit");
  ASSERT_EQ(back.size(), envelopes.size() + 1);
  EXPECT_TRUE(SameEnvelopes(back, envelopes, envelopes.size()));
  EXPECT_TRUE(MessageDifferencer::Equals(back.back(), envelopes[1]));
  std::remove(path.c_str());
}

TEST(RecordingTest, ReadableAsPlainDelimitedStream) {
  // Any protobuf library reads a recording with its delimited-stream parser
  // and zlib's crc32; and a recording written that way reads back here.
  const Sample s = MakeSample(SampleEnvelopes());
  google::protobuf::io::ArrayInputStream in(s.bytes.data(), static_cast<int>(s.bytes.size()));
  v1::RecordingHeader header;
  bool clean_eof = false;
  ASSERT_TRUE(google::protobuf::util::ParseDelimitedFromZeroCopyStream(&header, &in, &clean_eof));
  EXPECT_EQ(header.magic(), "viwid-recording");
  size_t n = 0;
  v1::Record record;
  while (google::protobuf::util::ParseDelimitedFromZeroCopyStream(&record, &in, &clean_eof)) {
    const std::string& b = record.envelope();
    EXPECT_EQ(record.crc32(), crc32(0L, reinterpret_cast<const Bytef*>(b.data()), b.size()));
    ++n;
  }
  EXPECT_TRUE(clean_eof);
  EXPECT_EQ(n, SampleEnvelopes().size());

  std::ostringstream out;
  header.set_producer("hand-written");
  ASSERT_TRUE(google::protobuf::util::SerializeDelimitedToOstream(header, &out));
  const std::string bytes = SampleEnvelopes()[2].SerializeAsString();
  record.set_envelope(bytes);
  record.set_crc32(crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
  ASSERT_TRUE(google::protobuf::util::SerializeDelimitedToOstream(record, &out));
  const ReadResult r = ReadBytes(out.str());
  ASSERT_TRUE(r.opened) << r.error.message;
  EXPECT_TRUE(r.error.ok()) << r.error.message;
  ASSERT_EQ(r.envelopes.size(), 1u);
  EXPECT_TRUE(MessageDifferencer::Equals(r.envelopes[0], SampleEnvelopes()[2]));
}

// Cut the file at every byte: every record entirely before the cut comes back,
// and the cut is reported with the damaged record's offset. A cut exactly
// between two records cannot be seen (the format has no trailer): the file
// then reads as a shorter, complete recording.
void CheckEveryCut(bool via_file) {
  const auto envelopes = SampleEnvelopes();
  const Sample s = MakeSample(envelopes);
  const std::string path = TempPath("cut");
  for (size_t cut = 0; cut < s.bytes.size(); ++cut) {
    const std::string prefix = s.bytes.substr(0, cut);
    ReadResult r;
    if (via_file) {
      std::ofstream(path, std::ios::binary | std::ios::trunc) << prefix;
      RecordingReader reader;
      r.opened = reader.Open(path);
      v1::Envelope e;
      while (reader.Next(&e)) r.envelopes.push_back(e);
      r.error = reader.error();
    } else {
      r = ReadBytes(prefix);
    }
    size_t complete = 0;  // records entirely before the cut
    while (complete + 1 < s.starts.size() && s.starts[complete + 1] <= cut) ++complete;
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    if (cut == 0) {
      EXPECT_EQ(r.error.kind, RecordingErrorKind::kBadHeader);
      continue;
    }
    if (cut < s.starts[0]) {
      EXPECT_FALSE(r.opened);
      EXPECT_EQ(r.error.kind, RecordingErrorKind::kTruncated) << r.error.message;
      EXPECT_EQ(r.error.offset, 0u);
      continue;
    }
    ASSERT_TRUE(r.opened) << r.error.message;
    ASSERT_EQ(r.envelopes.size(), complete);
    EXPECT_TRUE(SameEnvelopes(r.envelopes, envelopes, complete));
    if (cut == s.starts[complete]) {
      EXPECT_TRUE(r.error.ok()) << r.error.message;  // between records: invisible
    } else {
      EXPECT_EQ(r.error.kind, RecordingErrorKind::kTruncated) << r.error.message;
      EXPECT_EQ(r.error.offset, s.starts[complete]);
      EXPECT_EQ(r.error.record_index, complete);
      EXPECT_EQ(r.error.message.rfind("truncated at byte " + std::to_string(cut) + ": record " +
                                          std::to_string(complete) + " at byte " +
                                          std::to_string(s.starts[complete]),
                                      0),
                0u)
          << r.error.message;
    }
  }
  std::remove(path.c_str());
}

TEST(RecordingTest, TruncatedAtEveryByteInMemory) { CheckEveryCut(false); }
TEST(RecordingTest, TruncatedAtEveryByteOnDisk) { CheckEveryCut(true); }

// Flip one byte at every offset (three different bit patterns). A damaged
// record is always detected (CRC-32 catches every error burst up to 32 bits in
// the envelope; damage to the framing breaks the parse or the checksum). The
// header carries no checksum, so a flip inside its free-text or time fields
// reads back as a different header: that is the one undetectable case, and the
// test checks it is the only one (every record still reads back intact).
TEST(RecordingTest, FlippedByteAtEveryOffset) {
  // Damaged header strings make protobuf log one line each (invalid UTF-8).
  const google::protobuf::LogSilencer quiet;
  const auto envelopes = SampleEnvelopes();
  const Sample s = MakeSample(envelopes);
  size_t detected = 0, header_only = 0, silent = 0;
  for (size_t at = 0; at < s.bytes.size(); ++at) {
    for (unsigned mask : {0x01u, 0x80u, 0xffu}) {
      std::string damaged = s.bytes;
      damaged[at] = static_cast<char>(static_cast<unsigned char>(damaged[at]) ^ mask);
      const ReadResult r = ReadBytes(damaged);
      if (!r.opened || !r.error.ok()) {
        ++detected;
        // Whatever was returned before the damage is genuine.
        EXPECT_TRUE(SameEnvelopes(r.envelopes, envelopes, r.envelopes.size()))
            << "byte " << at << " mask " << mask;
        if (at >= s.starts[0]) {
          EXPECT_LE(r.error.offset, at) << "byte " << at << ": " << r.error.message;
        }
        continue;
      }
      const bool records_intact = r.envelopes.size() == envelopes.size() &&
                                  SameEnvelopes(r.envelopes, envelopes, envelopes.size());
      if (at < s.starts[0] && records_intact) {
        ++header_only;
      } else {
        ++silent;
        ADD_FAILURE() << "undetected damage at byte " << at << " mask " << mask;
      }
    }
  }
  EXPECT_EQ(silent, 0u);
  EXPECT_GT(detected, 0u);
  // Only header bytes can go unnoticed, and not every header byte (magic,
  // version and framing are checked).
  EXPECT_LT(header_only, 3 * s.starts[0]);
  RecordProperty("flips_detected", static_cast<int>(detected));
  RecordProperty("flips_header_only", static_cast<int>(header_only));
}

TEST(RecordingTest, ChecksumMismatchNamesRecordAndOffset) {
  const auto envelopes = SampleEnvelopes();
  Sample s = MakeSample(envelopes);
  // The last byte of record 2 belongs to its CRC; the middle is envelope data.
  const uint64_t mid = (s.starts[2] + s.starts[3]) / 2;
  s.bytes[mid] = static_cast<char>(s.bytes[mid] ^ 0x10);
  const ReadResult r = ReadBytes(s.bytes);
  ASSERT_EQ(r.envelopes.size(), 2u);
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kChecksum);
  EXPECT_EQ(r.error.offset, s.starts[2]);
  EXPECT_EQ(r.error.message,
            "checksum mismatch in record 2 at byte " + std::to_string(s.starts[2]));
}

TEST(RecordingTest, OversizedAndMalformedLengthsAreRefused) {
  const Sample s = MakeSample({});
  // 1 GiB declared, 3 bytes present: refused by the limit, not allocated.
  std::string big = s.bytes + std::string("\x80\x80\x80\x80\x04xyz", 8);
  ReadResult r = ReadBytes(big);
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kTooLarge) << r.error.message;
  EXPECT_EQ(r.error.offset, s.starts[0]);
  EXPECT_NE(r.error.message.find("1073741824"), std::string::npos) << r.error.message;
  // Eleven continuation bytes: no varint.
  r = ReadBytes(s.bytes + std::string(11, '\xff'));
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kMalformed) << r.error.message;
  // A genuine record over a tightened limit.
  const Sample one = MakeSample({SampleEnvelopes()[0]});
  RecordingLimits tight;
  tight.max_record_bytes = 16;
  r = ReadBytes(one.bytes, tight);
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kTooLarge);
  // A frame that is not a Record.
  r = ReadBytes(s.bytes + std::string("\x02\xff\xff", 3));
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kMalformed) << r.error.message;
}

TEST(RecordingTest, ForeignFilesAreRefused) {
  ReadResult r = ReadBytes("");
  EXPECT_FALSE(r.opened);
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kBadHeader);
  EXPECT_NE(r.error.message.find("empty"), std::string::npos);

  r = ReadBytes("\x05hello");  // a frame, but no header in it
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kBadHeader);

  v1::RecordingHeader h = SampleHeader();
  h.set_magic("something-else");
  h.set_format_version(1);
  std::ostringstream out;
  google::protobuf::util::SerializeDelimitedToOstream(h, &out);
  r = ReadBytes(out.str());
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kBadHeader);
  EXPECT_NE(r.error.message.find("magic"), std::string::npos);

  h.set_magic(kRecordingMagic);
  h.set_format_version(2);
  out.str("");
  google::protobuf::util::SerializeDelimitedToOstream(h, &out);
  r = ReadBytes(out.str());
  EXPECT_EQ(r.error.kind, RecordingErrorKind::kBadHeader);
  EXPECT_NE(r.error.message.find("version 2"), std::string::npos) << r.error.message;

  RecordingReader reader;
  EXPECT_FALSE(reader.Open("/nonexistent/x.viwidrec"));
  EXPECT_EQ(reader.error().kind, RecordingErrorKind::kIo);
  EXPECT_NE(reader.error().message.find("/nonexistent/x.viwidrec"), std::string::npos);
  v1::Envelope e;
  EXPECT_FALSE(reader.Next(&e));
}

TEST(RecordingTest, WriterReportsUnwritablePath) {
  RecordingWriter w;
  std::string error;
  EXPECT_FALSE(w.Open("/nonexistent/dir/x.viwidrec", SampleHeader(), &error));
  EXPECT_NE(error.find("/nonexistent/dir/x.viwidrec"), std::string::npos) << error;
  EXPECT_FALSE(w.Append(SampleEnvelopes()[0], &error));
}

}  // namespace
}  // namespace viwid::io
