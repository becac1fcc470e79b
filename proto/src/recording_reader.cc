// Recording reader. The framing is protobuf's delimited stream, but it is read
// here frame by frame with a CodedInputStream instead of
// ParseDelimitedFromZeroCopyStream, to tell a clean end, a cut, a malformed
// prefix and an oversized length apart, to know each frame's byte offset, and
// to refuse an oversized length before allocating for it.
#include <fcntl.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/unknown_field_set.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <istream>

#include "crc32.h"
#include "viwid/io/recording.h"

namespace viwid::io {
namespace {

using google::protobuf::io::CodedInputStream;

std::string At(uint64_t offset) { return " at byte " + std::to_string(offset); }

std::string RecordAt(uint64_t index, uint64_t offset) {
  return "record " + std::to_string(index) + At(offset);
}

}  // namespace

RecordingReader::RecordingReader(RecordingLimits limits) : limits_(limits) {}

RecordingReader::~RecordingReader() = default;

bool RecordingReader::Open(const std::string& path) {
  name_ = path;
  stream_.reset();
  file_ = nullptr;
  istream_ = nullptr;
  records_ = 0;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return Fail(RecordingErrorKind::kIo, 0,
                "cannot open recording " + path + ": " + std::strerror(errno));
  }
  auto file = std::make_unique<google::protobuf::io::FileInputStream>(fd);
  file->SetCloseOnDelete(true);
  file_ = file.get();
  istream_ = nullptr;
  stream_ = std::move(file);
  return Start();
}

bool RecordingReader::Open(std::istream* in) {
  name_ = "recording stream";
  file_ = nullptr;
  istream_ = in;
  stream_ = std::make_unique<google::protobuf::io::IstreamInputStream>(in);
  return Start();
}

uint64_t RecordingReader::offset() const {
  return stream_ ? static_cast<uint64_t>(stream_->ByteCount()) : 0;
}

bool RecordingReader::Fail(RecordingErrorKind kind, uint64_t offset, std::string message) {
  error_.kind = kind;
  error_.offset = offset;
  error_.record_index = records_;
  error_.message = std::move(message);
  done_ = true;
  return false;
}

RecordingReader::Frame RecordingReader::ReadFrame(uint64_t max_bytes, std::string* payload,
                                                  FrameInfo* info) {
  info->start = offset();
  info->declared = 0;
  Frame result = Frame::kOk;
  {
    // One CodedInputStream per frame (as delimited_message_util does): its
    // destructor hands unread bytes back, so ByteCount() stays exact and its
    // 2 GiB total-bytes limit never applies to the whole file.
    CodedInputStream in(stream_.get());
    // The varint prefix byte by byte: the first missing byte is a clean end,
    // a later one a cut; more than 10 bytes or bits beyond 64 are malformed.
    uint64_t length = 0;
    for (int i = 0;; ++i) {
      uint8_t b = 0;
      if (!in.ReadRaw(&b, 1)) {
        result = i == 0 ? Frame::kEnd : Frame::kTruncated;
        break;
      }
      if (i == 9 && b > 1) {
        result = Frame::kMalformed;
        break;
      }
      length |= static_cast<uint64_t>(b & 0x7f) << (7 * i);
      if ((b & 0x80) == 0) break;
      if (i == 9) {
        result = Frame::kMalformed;
        break;
      }
    }
    if (result == Frame::kOk) {
      info->declared = length;
      if (length > max_bytes || length > static_cast<uint64_t>(INT_MAX)) {
        result = Frame::kTooLarge;
      } else if (!in.ReadString(payload, static_cast<int>(length))) {
        result = Frame::kTruncated;
      }
    }
  }
  info->end = offset();
  // A read error looks like an end of data to CodedInputStream; ask the source.
  if (result == Frame::kEnd || result == Frame::kTruncated) {
    if ((file_ != nullptr && file_->GetErrno() != 0) || (istream_ != nullptr && istream_->bad())) {
      return Frame::kIo;
    }
  }
  return result;
}

bool RecordingReader::Start() {
  header_.Clear();
  error_ = RecordingError();
  records_ = 0;
  done_ = false;
  FrameInfo f;
  const std::string not_ours = name_ + " is not a viwid recording: ";
  switch (ReadFrame(limits_.max_header_bytes, &buffer_, &f)) {
    case Frame::kOk:
      break;
    case Frame::kEnd:
      return Fail(RecordingErrorKind::kBadHeader, 0, not_ours + "the file is empty");
    case Frame::kTruncated:
      return Fail(RecordingErrorKind::kTruncated, 0,
                  "truncated at byte " + std::to_string(f.end) + ": the header of " + name_ +
                      " is incomplete (or this is not a viwid recording)");
    case Frame::kMalformed:
      return Fail(RecordingErrorKind::kBadHeader, 0, not_ours + "malformed header length");
    case Frame::kTooLarge:
      return Fail(RecordingErrorKind::kBadHeader, 0,
                  not_ours + "header length " + std::to_string(f.declared) + " exceeds " +
                      std::to_string(limits_.max_header_bytes));
    case Frame::kIo:
      return Fail(RecordingErrorKind::kIo, 0,
                  "read error in " + name_ + ": " + std::strerror(file_ ? file_->GetErrno() : EIO));
  }
  if (!header_.ParseFromString(buffer_)) {
    header_.Clear();
    return Fail(RecordingErrorKind::kBadHeader, 0, not_ours + "the header does not parse");
  }
  if (header_.magic() != kRecordingMagic) {
    header_.Clear();
    return Fail(RecordingErrorKind::kBadHeader, 0, not_ours + "wrong magic");
  }
  if (header_.format_version() != kRecordingFormatVersion) {
    const uint32_t v = header_.format_version();
    header_.Clear();
    return Fail(RecordingErrorKind::kBadHeader, 0,
                name_ + ": recording format version " + std::to_string(v) +
                    " is not supported (this build reads version " +
                    std::to_string(kRecordingFormatVersion) + ")");
  }
  return true;
}

bool RecordingReader::Next(v1::Envelope* out) {
  if (done_) return false;
  FrameInfo f;
  const uint64_t k = records_;
  switch (ReadFrame(limits_.max_record_bytes, &buffer_, &f)) {
    case Frame::kOk:
      break;
    case Frame::kEnd:
      done_ = true;
      return false;
    case Frame::kTruncated: {
      std::string what = "truncated at byte " + std::to_string(f.end) + ": " +
                         RecordAt(k, f.start) + " is incomplete";
      if (f.declared > 0) {
        what += " (" + std::to_string(f.declared) + " bytes declared)";
      }
      return Fail(RecordingErrorKind::kTruncated, f.start, what);
    }
    case Frame::kMalformed:
      return Fail(RecordingErrorKind::kMalformed, f.start,
                  "malformed length prefix of " + RecordAt(k, f.start));
    case Frame::kTooLarge:
      return Fail(RecordingErrorKind::kTooLarge, f.start,
                  RecordAt(k, f.start) + " declares " + std::to_string(f.declared) +
                      " bytes, more than the limit of " + std::to_string(limits_.max_record_bytes));
    case Frame::kIo:
      return Fail(RecordingErrorKind::kIo, f.start,
                  "read error in " + name_ + At(f.end) + ": " +
                      std::strerror(file_ ? file_->GetErrno() : EIO));
  }
  v1::Record record;
  // A Record has exactly two fields. Extra (unknown) fields can only come from
  // damage, e.g. a corrupted length that swallowed the next record, so they
  // are refused rather than skipped.
  if (!record.ParseFromString(buffer_) ||
      !record.GetReflection()->GetUnknownFields(record).empty()) {
    return Fail(RecordingErrorKind::kMalformed, f.start, RecordAt(k, f.start) + " does not parse");
  }
  const std::string& bytes = record.envelope();
  if (Crc32(bytes) != record.crc32()) {
    return Fail(RecordingErrorKind::kChecksum, f.start,
                "checksum mismatch in " + RecordAt(k, f.start));
  }
  if (!out->ParseFromString(bytes)) {
    out->Clear();
    return Fail(RecordingErrorKind::kMalformed, f.start,
                "the envelope in " + RecordAt(k, f.start) + " does not parse");
  }
  ++records_;
  return true;
}

bool ReadRecording(const std::string& path, v1::RecordingHeader* header,
                   std::vector<v1::Envelope>* envelopes, RecordingError* error,
                   RecordingLimits limits) {
  envelopes->clear();
  RecordingReader reader(limits);
  if (!reader.Open(path)) {
    *error = reader.error();
    return false;
  }
  *header = reader.header();
  v1::Envelope e;
  while (reader.Next(&e)) envelopes->push_back(e);
  *error = reader.error();
  return error->ok();
}

}  // namespace viwid::io
