// Command-line parsing for the subcommands: `--name VALUE`, `--name=VALUE`,
// boolean `--name`, repeatable options, positionals, and a generated --help.
// (gflags' process-wide flags don't fit a tool whose subcommands each have
// their own options.)
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace viwid::tool {

// Wrong usage: main prints it with a pointer to --help and exits with 2.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& m) : std::runtime_error(m) {}
};

class ArgParser {
 public:
  // `usage` is the synopsis after "viwid <command>", e.g. "R [--speed X | --fast]".
  ArgParser(std::string command, std::string usage, std::string description);

  void AddFlag(const std::string& name, const std::string& help);
  void AddOption(const std::string& name, const std::string& metavar, const std::string& help,
                 const std::string& default_value = "");
  // Repeatable; one occurrence may also take several values ("--csi a.npz b.npz").
  void AddMultiOption(const std::string& name, const std::string& metavar, const std::string& help);
  void AddPositional(const std::string& name, const std::string& help, bool required = true);

  // Parses argv[first..argc). Throws UsageError. Returns false when --help/-h
  // was given (the caller prints Help() and exits 0).
  bool Parse(int argc, char** argv, int first = 2);

  bool Has(const std::string& name) const;         // given on the command line
  std::string Get(const std::string& name) const;  // value or default
  std::vector<std::string> GetAll(const std::string& name) const;
  double GetDouble(const std::string& name) const;  // UsageError if not a number
  int64_t GetInt(const std::string& name) const;    // UsageError if not an int64
  // The same within [min, max] (UsageError outside), for values kept as int.
  int GetInt(const std::string& name, int min, int max) const;
  bool GetFlag(const std::string& name) const { return Has(name); }

  std::string Help() const;

 private:
  struct Spec {
    std::string name, metavar, help, default_value;
    enum Kind { kFlag, kOption, kMulti } kind = kFlag;
  };
  struct Positional {
    std::string name, help;
    bool required = true;
  };
  const Spec* Find(const std::string& name) const;

  std::string command_, usage_, description_;
  std::vector<Spec> specs_;
  std::vector<Positional> positionals_;
  std::map<std::string, std::vector<std::string>> values_;
};

}  // namespace viwid::tool
