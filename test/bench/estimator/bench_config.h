// Named estimator configurations shared by the estimator benchmarks
// (accuracy, trace): the defaults and the variants the tables compare, plus
// key=value overrides of individual tunables for sweeps, so that a measured
// point in docs/estimator.md can be reproduced from the command line.
#pragma once

#include <string>

#include "viwid/estimator/options.h"
#include "viwid/estimator/tuning.h"
#include "viwid/sim/scenario.h"

namespace viwid::est::bench {

struct Config {
  std::string name;
  EstimatorOptions options;
  EstimatorTuning tuning;
  bool batch = false;  // score the final keyframes after a full solve (offline optimum)
};

// name: viwid (the defaults), huber, rssi (RSSI-peak initialization), batch
// (nothing marginalized), causal (the same, scored online), authors (the
// paper's configuration), nobias, nothin (no thinning). Unknown names throw
// std::invalid_argument. `base`: the options the named configuration changes
// (e.g. the daemon's defaults for a validation run); null: the run's own
// (testing::OptionsFor).
Config MakeConfig(const std::string& name, const sim::SimulatedRun& run,
                  const EstimatorOptions* base = nullptr);

// Applies "key=value,key=value" overrides (see the list in bench_config.cc);
// throws std::invalid_argument on an unknown key or a malformed value.
void ApplyOverrides(const std::string& overrides, Config* config);

// The accepted override keys, one per line, for --help.
std::string OverrideKeys();

}  // namespace viwid::est::bench
