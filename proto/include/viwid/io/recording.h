// Recordings (recording.proto): a RecordingHeader followed by Records, each a
// varint byte count and that many bytes (protobuf's delimited stream). A Record
// holds one serialized Envelope and the zlib CRC-32 of those bytes.
//
// The reader never trusts the file: a damaged file yields every envelope
// before the damage and then one error naming the byte offset of the damaged
// record; a declared length beyond the limit is refused before any allocation.
// Records count from 0; the header is not a record.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "viwid/v1/envelope.pb.h"
#include "viwid/v1/recording.pb.h"

namespace google::protobuf::io {
class FileInputStream;
class ZeroCopyInputStream;
}  // namespace google::protobuf::io

namespace viwid::io {

inline constexpr char kRecordingMagic[] = "viwid-recording";
inline constexpr uint32_t kRecordingFormatVersion = 1;

struct RecordingLimits {
  uint64_t max_header_bytes = 1 << 20;   // 1 MiB
  uint64_t max_record_bytes = 64 << 20;  // 64 MiB: far above any envelope the daemon accepts
};

enum class RecordingErrorKind {
  kNone = 0,   // no error (a clean end of the file)
  kIo,         // the operating system failed to read or write
  kBadHeader,  // not a viwid recording, or a version this build cannot read
  kTruncated,  // the file ends inside the header or a record
  kChecksum,   // a record's CRC-32 does not match its envelope bytes
  kMalformed,  // a length prefix, record or envelope that does not parse
  kTooLarge,   // a declared length beyond RecordingLimits
};

struct RecordingError {
  RecordingErrorKind kind = RecordingErrorKind::kNone;
  uint64_t offset = 0;        // byte offset where the damaged header/record starts
  uint64_t record_index = 0;  // which record (0-based); 0 for header errors
  std::string message;        // e.g. "checksum mismatch in record 3 at byte 412"

  bool ok() const { return kind == RecordingErrorKind::kNone; }
};

// Appends Records to a new recording. Not thread-safe; one writer per file.
class RecordingWriter {
 public:
  RecordingWriter();
  ~RecordingWriter();  // closes (errors at that point are lost: call Close())
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Creates or truncates `path` and writes the header. The writer sets
  // `magic` and `format_version`, and `created_unix_ns` when it is 0.
  bool Open(const std::string& path, const v1::RecordingHeader& header, std::string* error);
  // Same, writing to a stream the caller owns and keeps alive (stdout, tests).
  bool Open(std::ostream* out, const v1::RecordingHeader& header, std::string* error);

  bool Append(const v1::Envelope& envelope, std::string* error);
  // Appends bytes that already are a serialized Envelope (e.g. a message from
  // the daemon's socket), without parsing them again.
  bool AppendSerialized(std::string_view envelope_bytes, std::string* error);

  bool Flush(std::string* error);
  // Flushes and closes the file; further Appends fail. Safe to call twice.
  bool Close(std::string* error);

  uint64_t records_written() const { return records_; }
  uint64_t bytes_written() const { return bytes_; }

 private:
  bool Start(std::ostream* out, const std::string& name, const v1::RecordingHeader& header,
             std::string* error);
  bool WriteDelimited(const google::protobuf::MessageLite& msg, std::string* error);

  std::unique_ptr<std::ofstream> file_;
  std::ostream* out_ = nullptr;
  std::string name_;  // for error messages
  uint64_t records_ = 0;
  uint64_t bytes_ = 0;
};

// Reads a recording front to back.
class RecordingReader {
 public:
  explicit RecordingReader(RecordingLimits limits = {});
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  // Opens `path` and reads the header; false (with error()) when the file
  // cannot be opened or is not a recording this build can read.
  bool Open(const std::string& path);
  // Same, reading from a stream the caller owns and keeps alive.
  bool Open(std::istream* in);

  const v1::RecordingHeader& header() const { return header_; }

  // The next envelope. Returns false at the end of the file (error().ok())
  // or at damage (error() says what and where); every later call returns
  // false with the same error.
  bool Next(v1::Envelope* out);

  const RecordingError& error() const { return error_; }
  uint64_t records_read() const { return records_; }
  uint64_t offset() const;  // bytes consumed: the start of the next record

 private:
  enum class Frame { kOk, kEnd, kTruncated, kMalformed, kTooLarge, kIo };
  struct FrameInfo {
    uint64_t start = 0;     // offset of the length prefix
    uint64_t declared = 0;  // declared payload length
    uint64_t end = 0;       // offset after the frame, or where the data ran out
  };
  bool Start();
  Frame ReadFrame(uint64_t max_bytes, std::string* payload, FrameInfo* info);
  bool Fail(RecordingErrorKind kind, uint64_t offset, std::string message);

  RecordingLimits limits_;
  std::unique_ptr<google::protobuf::io::ZeroCopyInputStream> stream_;
  google::protobuf::io::FileInputStream* file_ = nullptr;  // = stream_ when reading a file
  std::istream* istream_ = nullptr;
  std::string name_;
  v1::RecordingHeader header_;
  RecordingError error_;
  uint64_t records_ = 0;
  bool done_ = true;
  std::string buffer_;  // reused frame buffer
};

// Reads a whole recording into memory (tests, small tools). Returns false on
// damage with *error set; *envelopes then holds every envelope before it.
bool ReadRecording(const std::string& path, v1::RecordingHeader* header,
                   std::vector<v1::Envelope>* envelopes, RecordingError* error,
                   RecordingLimits limits = {});

}  // namespace viwid::io
