// The error every reader of user files throws: the message names the file and,
// where it applies, the 1-based line ("odom.tum:17: expected 8 fields, got 7").
#pragma once

#include <stdexcept>
#include <string>

namespace viwid::tool {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const std::string& file, int line, const std::string& message)
      : std::runtime_error(file + ":" + std::to_string(line) + ": " + message) {}
};

}  // namespace viwid::tool
