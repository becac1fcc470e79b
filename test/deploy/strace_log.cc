#include "strace_log.h"

#include <regex>
#include <sstream>

#include "deploy_util.h"

namespace viwid::deploy_test {
namespace {

// Calls whose string arguments are paths.
const std::set<std::string> kPathCalls = {"open",       "openat",    "openat2",
                                          "creat",      "access",    "faccessat",
                                          "faccessat2", "stat",      "lstat",
                                          "newfstatat", "statx",     "readlink",
                                          "readlinkat", "execve",    "chdir",
                                          "mkdir",      "mkdirat",   "rename",
                                          "renameat",   "renameat2", "unlink",
                                          "unlinkat",   "rmdir",     "link",
                                          "linkat",     "symlink",   "symlinkat",
                                          "chmod",      "fchmodat",  "truncate",
                                          "mknod",      "mknodat",   "bind",
                                          "connect",    "utimensat", "chown",
                                          "fchownat",   "lchown",    "inotify_add_watch"};
// Of those, the ones that change the file system whatever their flags.
const std::set<std::string> kModifyingCalls = {
    "mkdir",   "mkdirat", "rename",    "renameat",  "renameat2", "unlink",   "unlinkat", "rmdir",
    "link",    "linkat",  "symlink",   "symlinkat", "chmod",     "fchmodat", "truncate", "mknod",
    "mknodat", "bind",    "utimensat", "chown",     "fchownat",  "lchown"};

bool OpensForWriting(const std::string& args) {
  for (const char* flag : {"O_WRONLY", "O_RDWR", "O_CREAT", "O_TRUNC", "O_APPEND"}) {
    if (args.find(flag) != std::string::npos) return true;
  }
  return false;
}

void AddPaths(const std::string& name, const std::string& args, StraceLog* log) {
  // bind() and connect() name a file only for AF_UNIX; an IP address is no path.
  if ((name == "bind" || name == "connect") &&
      args.find("sa_family=AF_UNIX") == std::string::npos) {
    return;
  }
  // Optional dirfd (AT_FDCWD, or "3</dir>" with -y), then a quoted string.
  static const std::regex path_arg(R"re((?:(AT_FDCWD|\d+<([^>]*)>), )?"((?:[^"\\]|\\.)*)")re");
  const bool write =
      kModifyingCalls.count(name) > 0 ||
      ((name == "open" || name == "openat" || name == "openat2" || name == "creat") &&
       OpensForWriting(args));
  for (auto it = std::sregex_iterator(args.begin(), args.end(), path_arg);
       it != std::sregex_iterator(); ++it) {
    std::string path = (*it)[3];
    if (path.empty()) continue;  // AT_EMPTY_PATH: the fd itself
    if (path[0] != '/' && (*it)[2].matched) path = std::string((*it)[2]) + "/" + path;
    log->paths.push_back({name, path, write});
    if (name == "execve") break;  // the rest are argv and the environment
  }
}

}  // namespace

StraceLog ParseStrace(const std::string& text) {
  StraceLog log;
  static const std::regex call(R"(^(\d+) +([a-z0-9_]+)\((.*)$)");
  static const std::regex family(R"(^(AF_[A-Z0-9]+))");
  for (const std::string& line : SplitLines(text)) {
    std::smatch m;
    if (!std::regex_match(line, m, call)) continue;  // resumed, signals, exits
    if (log.first_pid < 0) log.first_pid = std::stoi(m[1]);
    const std::string name = m[2], args = m[3];
    log.syscalls.insert(name);
    std::smatch f;
    if ((name == "socket" || name == "socketpair") && std::regex_search(args, f, family)) {
      log.socket_families.insert(f[1]);
    }
    const bool exec = args.find("PROT_EXEC") != std::string::npos;
    const bool writable = args.find("PROT_WRITE") != std::string::npos;
    // MemoryDenyWriteExecute= refuses W+X mappings and any later PROT_EXEC.
    if ((name == "mmap" && exec && writable) ||
        ((name == "mprotect" || name == "pkey_mprotect") && exec) ||
        (name == "shmat" && args.find("SHM_EXEC") != std::string::npos)) {
      log.executable_memory.push_back(line);
    }
    if (kPathCalls.count(name) > 0) AddPaths(name, args, &log);
  }
  return log;
}

std::map<std::string, std::vector<std::string>> ParseSyscallGroups(const std::string& text) {
  std::map<std::string, std::vector<std::string>> groups;
  std::string current;
  for (const std::string& line : SplitLines(text)) {
    if (line.empty()) continue;
    if (line[0] == '@') {
      current = line.substr(0, line.find_first_of(" \t"));
      groups[current];
      continue;
    }
    if (current.empty() || (line[0] != ' ' && line[0] != '\t')) continue;
    std::stringstream words(line);
    std::string member;
    words >> member;
    if (!member.empty() && member[0] != '#') groups[current].push_back(member);
  }
  return groups;
}

namespace {

void Expand(const std::string& item, const std::map<std::string, std::vector<std::string>>& groups,
            std::set<std::string>* out, int depth = 0) {
  if (item.empty() || item[0] != '@') {
    out->insert(item);
    return;
  }
  const auto it = groups.find(item);
  if (it == groups.end() || depth > 16) return;
  for (const std::string& m : it->second) Expand(m, groups, out, depth + 1);
}

}  // namespace

std::set<std::string> AllowedSyscalls(
    const std::vector<std::string>& filter_lines,
    const std::map<std::string, std::vector<std::string>>& groups) {
  std::set<std::string> allowed;
  bool started = false;
  for (const std::string& line : filter_lines) {
    const bool deny = !line.empty() && line[0] == '~';
    std::stringstream words(deny ? line.substr(1) : line);
    std::string item;
    std::set<std::string> items;
    while (words >> item) Expand(item, groups, &items);
    if (!deny && !started) {
      // systemd adds @default to every allow list (execve, exit, ...).
      Expand("@default", groups, &allowed);
      started = true;
    }
    for (const std::string& s : items) {
      if (deny) {
        allowed.erase(s);
      } else {
        allowed.insert(s);
      }
    }
  }
  return allowed;
}

}  // namespace viwid::deploy_test
