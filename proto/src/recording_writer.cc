// Recording writer: header, then one delimited Record per envelope, written
// with protobuf's delimited_message_util so any protobuf library reads it.
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/util/delimited_message_util.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>

#include "crc32.h"
#include "viwid/io/recording.h"

namespace viwid::io {
namespace {

int64_t NowUnixNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

RecordingWriter::RecordingWriter() = default;

RecordingWriter::~RecordingWriter() {
  std::string ignored;
  Close(&ignored);
}

bool RecordingWriter::Open(const std::string& path, const v1::RecordingHeader& header,
                           std::string* error) {
  if (out_ != nullptr) {
    *error = "recording writer is already open on " + name_;
    return false;
  }
  auto file = std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc);
  if (!*file) {
    *error = "cannot create recording " + path + ": " + std::strerror(errno);
    return false;
  }
  file_ = std::move(file);
  if (!Start(file_.get(), path, header, error)) {
    file_.reset();
    return false;
  }
  return true;
}

bool RecordingWriter::Open(std::ostream* out, const v1::RecordingHeader& header,
                           std::string* error) {
  if (out_ != nullptr) {
    *error = "recording writer is already open on " + name_;
    return false;
  }
  return Start(out, "recording stream", header, error);
}

bool RecordingWriter::Start(std::ostream* out, const std::string& name,
                            const v1::RecordingHeader& header, std::string* error) {
  out_ = out;
  name_ = name;
  records_ = 0;
  bytes_ = 0;
  v1::RecordingHeader h = header;
  h.set_magic(kRecordingMagic);
  h.set_format_version(kRecordingFormatVersion);
  if (h.created_unix_ns() == 0) h.set_created_unix_ns(NowUnixNs());
  if (!WriteDelimited(h, error)) {
    out_ = nullptr;
    return false;
  }
  return true;
}

bool RecordingWriter::WriteDelimited(const google::protobuf::MessageLite& msg, std::string* error) {
  if (out_ == nullptr) {
    *error = "recording writer is not open";
    return false;
  }
  const size_t size = msg.ByteSizeLong();
  if (!google::protobuf::util::SerializeDelimitedToOstream(msg, out_) || !out_->good()) {
    *error = "write to " + name_ + " failed: " + std::strerror(errno);
    return false;
  }
  bytes_ += google::protobuf::io::CodedOutputStream::VarintSize64(size) + size;
  return true;
}

bool RecordingWriter::Append(const v1::Envelope& envelope, std::string* error) {
  return AppendSerialized(envelope.SerializeAsString(), error);
}

bool RecordingWriter::AppendSerialized(std::string_view envelope_bytes, std::string* error) {
  v1::Record record;
  record.set_envelope(envelope_bytes.data(), envelope_bytes.size());
  record.set_crc32(Crc32(envelope_bytes));
  if (!WriteDelimited(record, error)) return false;
  ++records_;
  return true;
}

bool RecordingWriter::Flush(std::string* error) {
  if (out_ == nullptr) {
    *error = "recording writer is not open";
    return false;
  }
  out_->flush();
  if (!out_->good()) {
    *error = "flush of " + name_ + " failed: " + std::strerror(errno);
    return false;
  }
  return true;
}

bool RecordingWriter::Close(std::string* error) {
  if (out_ == nullptr) return true;
  bool ok = Flush(error);
  if (file_) {
    file_->close();
    if (ok && file_->fail()) {
      *error = "close of " + name_ + " failed: " + std::strerror(errno);
      ok = false;
    }
    file_.reset();
  }
  out_ = nullptr;
  return ok;
}

}  // namespace viwid::io
