// The daemon's configuration (config.proto): defaults, the text-format file,
// and range checks. Used by viwidd and by tools that print or check configs.
#pragma once

#include <string>

#include "viwid/v1/config.pb.h"

namespace google::protobuf {
class Message;
}

namespace viwid::io {

// Upper bound on a configuration file's size; a config is a few kB.
inline constexpr size_t kMaxConfigBytes = 1 << 20;

// A DaemonConfig with every singular field explicitly set to its documented
// default, so that printing it (ConfigToText) shows every tunable.
v1::DaemonConfig DefaultDaemonConfig();

// Sets every unset singular field of a proto2 message, recursively through
// its sub-messages, to its declared default. Repeated fields are left alone.
void FillDefaults(google::protobuf::Message* msg);

// Parses protobuf text format into *out (defaults filled in for everything
// the text does not set). On a syntax error, an unknown field, a bad value or
// a field given twice, returns false and sets *error to
// "<source_name>:<line>:<column>: <what>" (1-based line and column); *out is
// then left unchanged. Does not run CheckDaemonConfig.
bool ParseDaemonConfig(const std::string& text, const std::string& source_name,
                       v1::DaemonConfig* out, std::string* error);

// Reads and parses the file at `path` as ParseDaemonConfig does; a missing,
// unreadable or oversized file is an error naming the path.
bool LoadDaemonConfig(const std::string& path, v1::DaemonConfig* out, std::string* error);

// Range checks of values the daemon cannot work with (non-positive windows,
// rates or capacities, non-finite numbers, an array with no antennas, ...).
// Returns false with "<field path>: <problem>" in *error for the first one.
bool CheckDaemonConfig(const v1::DaemonConfig& config, std::string* error);

// The config in text format, one field per line (what LoadDaemonConfig reads).
std::string ConfigToText(const v1::DaemonConfig& config);

}  // namespace viwid::io
