#include "viwid/tool/args.h"

#include <cerrno>
#include <cstdlib>

#include "viwid/tool/text.h"

namespace viwid::tool {

ArgParser::ArgParser(std::string command, std::string usage, std::string description)
    : command_(std::move(command)),
      usage_(std::move(usage)),
      description_(std::move(description)) {}

void ArgParser::AddFlag(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, "", Spec::kFlag});
}
void ArgParser::AddOption(const std::string& name, const std::string& metavar,
                          const std::string& help, const std::string& default_value) {
  specs_.push_back({name, metavar, help, default_value, Spec::kOption});
}
void ArgParser::AddMultiOption(const std::string& name, const std::string& metavar,
                               const std::string& help) {
  specs_.push_back({name, metavar, help, "", Spec::kMulti});
}
void ArgParser::AddPositional(const std::string& name, const std::string& help, bool required) {
  positionals_.push_back({name, help, required});
}

const ArgParser::Spec* ArgParser::Find(const std::string& name) const {
  for (const Spec& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

bool ArgParser::Parse(int argc, char** argv, int first) {
  size_t next_positional = 0;
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") return false;
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      const size_t eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const Spec* s = Find(name);
      if (!s) throw UsageError("unknown option --" + name);
      if (s->kind == Spec::kFlag) {
        if (inline_value) throw UsageError("--" + name + " takes no value");
        values_[name].push_back("1");
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= argc) throw UsageError("--" + name + " needs a value (" + s->metavar + ")");
        value = argv[++i];
      }
      if (s->kind == Spec::kOption) {
        if (values_.count(name)) throw UsageError("--" + name + " given twice");
        values_[name] = {value};
      } else {
        values_[name].push_back(value);
        // Further values up to the next option belong to this one.
        while (!inline_value && i + 1 < argc && std::string(argv[i + 1]).rfind("-", 0) != 0 &&
               next_positional >= positionals_.size()) {
          values_[name].push_back(argv[++i]);
        }
      }
      continue;
    }
    if (next_positional >= positionals_.size()) throw UsageError("unexpected argument '" + a + "'");
    values_[positionals_[next_positional++].name] = {a};
  }
  for (size_t k = next_positional; k < positionals_.size(); ++k) {
    if (positionals_[k].required) throw UsageError("missing " + positionals_[k].name);
  }
  return true;
}

bool ArgParser::Has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::Get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end() && !it->second.empty()) return it->second.back();
  const Spec* s = Find(name);
  return s ? s->default_value : "";
}

std::vector<std::string> ArgParser::GetAll(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

double ArgParser::GetDouble(const std::string& name) const {
  double v = 0;
  const std::string s = Get(name);
  if (!ParseFiniteDouble(s, &v)) throw UsageError("--" + name + " '" + s + "' is not a number");
  return v;
}

int64_t ArgParser::GetInt(const std::string& name) const {
  const std::string s = Get(name);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size()) {
    throw UsageError("--" + name + " '" + s + "' is not an integer");
  }
  // strtoll saturates silently; a saturated value could pass a range check.
  if (errno == ERANGE) throw UsageError("--" + name + " '" + s + "' is out of range");
  return v;
}

int ArgParser::GetInt(const std::string& name, int min, int max) const {
  const int64_t v = GetInt(name);
  if (v < min || v > max) {
    throw UsageError("--" + name + " must be in " + std::to_string(min) + ".." +
                     std::to_string(max));
  }
  return static_cast<int>(v);
}

std::string ArgParser::Help() const {
  std::string out = "usage: viwid " + command_ + " " + usage_ + "\n\n" + description_ + "\n";
  if (!positionals_.empty()) {
    out += "\narguments:\n";
    for (const Positional& p : positionals_) {
      out += "  " + p.name + std::string(p.name.size() < 22 ? 22 - p.name.size() : 1, ' ') +
             p.help + (p.required ? "" : " (optional)") + "\n";
    }
  }
  out += "\noptions:\n";
  for (const Spec& s : specs_) {
    std::string left = "--" + s.name + (s.metavar.empty() ? "" : " " + s.metavar);
    if (s.kind == Spec::kMulti) left += " ...";
    out += "  " + left + std::string(left.size() < 22 ? 22 - left.size() : 1, ' ') + s.help;
    if (!s.default_value.empty()) out += " [default: " + s.default_value + "]";
    out += "\n";
  }
  out += "  -h, --help              this text\n";
  return out;
}

}  // namespace viwid::tool
