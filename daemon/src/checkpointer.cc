#include "viwid/daemon/checkpointer.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "viwid/daemon/endpoint_policy.h"
#include "viwid/daemon/translate.h"
#include "viwid/io/map_file.h"
#include "viwid/io/version.h"

namespace viwid::daemon {

Checkpointer::Checkpointer(std::string state_dir, size_t max_aps, Counters* counters)
    : state_dir_(std::move(state_dir)), max_aps_(max_aps), counters_(counters) {}

namespace {

// An AP still buffering has no position yet (the estimator reports it at the
// origin with a placeholder covariance). Loaded, it would become a dormant AP
// with a map prior at the origin, activated there by its next bearing without
// ever being initialized: a badly placed AP after every restart that caught
// one mid-buffering. So files hold, and loads take, positioned APs only
// (active or dormant); a buffering AP starts over from its next bearings.
v1::ApMap PositionedAps(const v1::ApMap& map) {
  v1::ApMap out = map;
  out.clear_aps();
  for (const auto& ap : map.aps()) {
    if (ap.state() != v1::AP_STATE_BUFFERING) *out.add_aps() = ap;
  }
  return out;
}

}  // namespace

void Checkpointer::Count(const std::string& name, uint64_t n) {
  if (counters_ != nullptr) counters_->Add(name, n);
}

bool Checkpointer::Save(const std::string& path, const v1::ApMap& map, std::string* error) {
  v1::MapFile file;
  file.set_daemon_version(io::Version());
  *file.mutable_map() = PositionedAps(map);
  return io::WriteMapFile(path, file, error);
}

bool Checkpointer::Load(const std::string& path, size_t max_aps,
                        std::vector<est::ApEstimate>* aps, std::string* error) {
  v1::MapFile file;
  if (!io::ReadMapFile(path, &file, error)) return false;
  std::string why;
  if (!FromProto(PositionedAps(file.map()), max_aps, aps, &why)) {
    *error = path + ": " + why;
    return false;
  }
  return true;
}

MapLoad Checkpointer::LoadAtStart(int64_t unix_now_s) {
  MapLoad result;
  const std::string p = path();
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0 && errno == ENOENT) {
    result.message = "no AP map checkpoint at " + p + "; starting with an empty map";
    return result;
  }
  std::string error;
  if (Load(p, max_aps_, &result.aps, &error)) {
    result.outcome = MapLoad::Outcome::kLoaded;
    result.message = "loaded " + std::to_string(result.aps.size()) + " APs from " + p;
    Count("persistence/loaded_aps", result.aps.size());
    return result;
  }
  result.aps.clear();
  result.outcome = MapLoad::Outcome::kSetAside;
  Count("persistence/checkpoint_set_aside");
  const std::string aside = p + ".corrupt-" + std::to_string(unix_now_s);
  if (std::rename(p.c_str(), aside.c_str()) == 0) {
    result.set_aside = aside;
    result.message = "AP map checkpoint unusable (" + error + "); moved it to " + aside +
                     " and starting with an empty map";
  } else {
    result.message = "AP map checkpoint unusable (" + error + ") and it cannot be moved aside (" +
                     std::strerror(errno) + "); starting with an empty map, the next " +
                     "checkpoint overwrites it";
  }
  return result;
}

std::vector<std::string> Checkpointer::RemoveStaleTemporaries() {
  std::vector<std::string> removed;
  DIR* dir = ::opendir(state_dir_.c_str());
  if (dir == nullptr) return removed;  // no state directory yet: nothing left over
  const std::string prefix = io::MapFileTemporaryPrefix(kCheckpointFileName);
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0) {
      stale.push_back(name);
    }
  }
  ::closedir(dir);
  for (const std::string& name : stale) {
    if (::unlink((state_dir_ + "/" + name).c_str()) == 0) removed.push_back(name);
  }
  if (!removed.empty()) Count("persistence/stale_temporaries_removed", removed.size());
  return removed;
}

bool Checkpointer::Checkpoint(const v1::ApMap& map, std::string* error) {
  // The map's timestamp moves with every snapshot; compare the APs that are
  // written only.
  v1::ApMap aps_only = PositionedAps(map);
  aps_only.clear_timestamp_ns();
  std::string key;
  aps_only.SerializeToString(&key);
  if (!last_written_.empty() && key == last_written_) {
    Count("persistence/checkpoints_unchanged");
    return true;
  }
  if (!MakeDirectories(state_dir_, 0700, error) || !Save(path(), map, error)) {
    Count("persistence/checkpoint_failures");
    return false;
  }
  last_written_ = std::move(key);
  Count("persistence/checkpoints_written");
  return true;
}

}  // namespace viwid::daemon
