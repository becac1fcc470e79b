// Reads an `strace -f -y -o FILE` log into what the unit's sandbox cares
// about: which system calls were made, which socket families were opened,
// whether memory was ever mapped writable and executable, and which paths
// were read or written. Also expands systemd's system call groups
// (`systemd-analyze syscall-filter`) into the set a unit's SystemCallFilter=
// lines allow.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

namespace viwid::deploy_test {

struct PathAccess {
  std::string syscall;
  std::string path;    // absolute when resolvable (dirfd decorations of -y), else as given
  bool write = false;  // creates, modifies, renames or removes
};

struct StraceLog {
  int first_pid = -1;  // the traced program's pid (the first line's)
  std::set<std::string> syscalls;
  std::set<std::string> socket_families;       // "AF_UNIX", ...
  std::vector<std::string> executable_memory;  // offending calls (MemoryDenyWriteExecute)
  std::vector<PathAccess> paths;
};

StraceLog ParseStrace(const std::string& text);

// `systemd-analyze syscall-filter` output -> group name ("@basic-io") ->
// member names (groups and syscalls, unexpanded).
std::map<std::string, std::vector<std::string>> ParseSyscallGroups(const std::string& text);

// The system calls the unit's SystemCallFilter= lines allow, in order: the
// first allow line starts the allow list, "~..." lines remove from it. The
// calls systemd always permits (execve, exit, ...) are included.
std::set<std::string> AllowedSyscalls(
    const std::vector<std::string>& filter_lines,
    const std::map<std::string, std::vector<std::string>>& groups);

}  // namespace viwid::deploy_test
