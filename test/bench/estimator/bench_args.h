// Command-line handling shared by the estimator bench tools: "--key value"
// pairs, --help, and clear errors instead of silently ignoring a trailing
// option without its value or running nothing for a misspelt choice.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "bench_config.h"

namespace viwid::est::bench {

// The (option, value) pairs of argv. Exits: --help or -h prints `usage` and
// the --set keys (status 0); an option without a value is an error (2).
inline std::vector<std::pair<std::string, std::string>> ParseArgPairs(int argc, char** argv,
                                                                      const char* usage) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      std::printf("%s\n--set keys:\n%s", usage, OverrideKeys().c_str());
      std::exit(0);
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value (--help lists the options)\n", k.c_str());
      std::exit(2);
    }
    pairs.emplace_back(k, argv[i + 1]);
  }
  return pairs;
}

// Exits with status 2 unless `value` of `option` is one of `allowed`.
inline void RequireOneOf(const std::string& option, const std::string& value,
                         std::initializer_list<const char*> allowed) {
  for (const char* a : allowed) {
    if (value == a) return;
  }
  std::fprintf(stderr, "%s: unknown value '%s'\n", option.c_str(), value.c_str());
  std::exit(2);
}

// Exits with status 2 unless `value` of `option` is at least `min`.
inline void RequireAtLeast(const std::string& option, int value, int min) {
  if (value >= min) return;
  std::fprintf(stderr, "%s must be at least %d\n", option.c_str(), min);
  std::exit(2);
}

// The message and status for an option a tool does not know.
inline int UnknownOption(const std::string& option) {
  std::fprintf(stderr, "unknown option %s (--help lists the options)\n", option.c_str());
  return 2;
}

// Runs a tool's main body; a configuration error (an unknown --config or
// --set key, a malformed value: bench_config.h throws) becomes a message and
// status 2 instead of std::terminate.
template <typename Body>
int RunReportingErrors(Body body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}

}  // namespace viwid::est::bench
