// The runs that viwid_bench_validation scores: directories in the format of
// the independent validation sets (groundtruth.tum, odometry.tum,
// bearings.csv, aps.csv, meta.json; ../shared/validation/README.md) and
// runs of the project's own simulator, both turned into one recording and
// scored the same way, so every figure comes from both sources side by side.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "biased_stretch.h"
#include "viwid/tool/eval.h"
#include "viwid/tool/tum.h"
#include "viwid/v1/config.pb.h"
#include "viwid/v1/envelope.pb.h"

namespace viwid::est::bench {

struct BenchRun {
  std::string name;
  std::string source;  // "validation" or "simulator"
  std::vector<v1::Envelope> inputs;  // odometry + bearings, time order
  tool::Trajectory groundtruth;
  tool::Trajectory odometry;
  std::vector<tool::ApPosition> aps;  // the true APs (scoring only)
  // Configuration the run needs beside the daemon's defaults (the array
  // mounting of a simulated run); applied before any --config.
  v1::DaemonConfig base_config;
};

// A whole text file (meta.json, a --config file); throws when it cannot be read.
std::string ReadText(const std::string& path);

// Whether a validation run's meta.json text names a linear array (its
// "array" object's "type": "linear"; either quote style).
bool MetaNamesLinearArray(const std::string& meta_json);

// Loads a validation-format directory. `ambiguous`: "auto" (front/back
// ambiguous when meta.json names a linear array), "yes" or "no".
BenchRun LoadValidationDir(const std::string& dir, const std::string& ambiguous);

// The project simulator's office (OfficeScenario), 23 min, square array.
// odometry: "vio" or "wheel".
BenchRun SimulateOfficeRun(const std::string& odometry, uint64_t seed, double duration_s);

// Writes the run's inputs as a recording (what `viwid import` writes).
void WriteRecording(const BenchRun& run, const std::string& path);

// Applies an injected biased stretch (biased_stretch.h) to a run's bearing
// envelopes; returns the number changed.
int InjectBiasedStretch(BenchRun* run, const testing::BiasedStretch& stretch);

// A diagnostic (--odometry-truth-until): the odometry becomes the truth up to
// `until_s` from its first time and drifts as recorded after it (the
// recorded increments appended to the true pose there), in the inputs and in
// the odometry-alone baseline alike. What the map inherits from the
// odometry's error before its first AP is placed is then zero; the rest of
// the error is the estimator's. Needs the odometry and the truth at the same
// timestamps (both sources have them); returns the samples replaced.
int OdometryTruthUntil(BenchRun* run, double until_s);

// The run from `start_s` after its first odometry time on (--starts): a new
// run over the same floor and APs that starts elsewhere, at another time of
// the odometry's drift. Everything before is dropped; the odometry is
// re-expressed so that it equals the truth at its new first sample (the
// convention of both sources: the odometry frame is the world at t0), its
// increments unchanged. The name gets "@<start_s>". Several starts of one
// run give more samples of the first minutes, which decide a run's map frame
// (docs/estimator.md, "What the online error is made of"). Throws when
// nothing is left or the truth is missing at the new first odometry time.
BenchRun StartRunAt(const BenchRun& run, double start_s);

}  // namespace viwid::est::bench
