// The AP map on disk (DESIGN §8): the periodic checkpoint in the state
// directory, its loading at start (a corrupt or incompatible file is renamed
// aside and the daemon starts fresh), and the files of save_map / load_map.
// Files are written atomically by io::WriteMapFile (temp file, fsync, rename,
// fsync of the directory) with a version and a CRC-32.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "viwid/daemon/counters.h"
#include "viwid/estimator/types.h"
#include "viwid/v1/estimates.pb.h"

namespace viwid::daemon {

inline constexpr char kCheckpointFileName[] = "ap_map.bin";

struct MapLoad {
  enum class Outcome { kNone, kLoaded, kSetAside };
  Outcome outcome = Outcome::kNone;
  std::vector<est::ApEstimate> aps;
  std::string message;     // for the log: what happened
  std::string set_aside;   // kSetAside: where the bad file went ("" if renaming failed)
};

class Checkpointer {
 public:
  // counters (may be null) get "persistence/..." entries.
  Checkpointer(std::string state_dir, size_t max_aps, Counters* counters);

  const std::string& state_dir() const { return state_dir_; }
  std::string path() const { return state_dir_ + "/" + kCheckpointFileName; }

  // Reads the checkpoint at start. Missing: kNone. Good: kLoaded. Corrupt,
  // incompatible or unreadable: renamed to "<path>.corrupt-<unix seconds>"
  // and kSetAside; the caller starts fresh.
  MapLoad LoadAtStart(int64_t unix_now_s);

  // Deletes the temporary files a checkpoint write killed before its rename
  // left in the state directory (only names with io::MapFileTemporaryPrefix
  // of the checkpoint; they are never read: the rename is what commits a
  // checkpoint). Counted "persistence/stale_temporaries_removed"; returns the
  // names removed. Call before the daemon's threads start.
  std::vector<std::string> RemoveStaleTemporaries();

  // Writes the checkpoint unless the map is byte-identical to the last one
  // written. Creates the state directory (0700) if needed. False + *error on
  // failure (the caller retries at the next interval).
  bool Checkpoint(const v1::ApMap& map, std::string* error);

  // save_map / load_map with an explicit file. Both keep only APs with a
  // position (not AP_STATE_BUFFERING; see checkpointer.cc).
  static bool Save(const std::string& path, const v1::ApMap& map, std::string* error);
  static bool Load(const std::string& path, size_t max_aps, std::vector<est::ApEstimate>* aps,
                   std::string* error);

 private:
  void Count(const std::string& name, uint64_t n = 1);

  const std::string state_dir_;
  const size_t max_aps_;
  Counters* counters_;
  std::string last_written_;  // serialized ApMap of the last good checkpoint
};

}  // namespace viwid::daemon
