// The AP life cycle: the AP table and every change of an AP's state.
//
//   new identity → buffering (bearings kept, no position; may be evicted
//   from a full table, ap_eviction.h) → active, placed by its RSSI peak or
//   by a confirmed triangulation of its rays → mature once its rays agree
//   with it and pin it down (then gated against; its marginalized bearings
//   enter the prior) ⇄ demoted when they stop agreeing → relocated (a
//   clearly better distant position, or a divergence back to buffering) →
//   dormant when unseen for ap_dormant_after_s (its marginal becomes its
//   persistent-map entry) → active again when seen, the map entry its prior.
//
// Dormancy and double counting: at dormancy the AP's unary factors (height
// prior, initialization prior, map prior, fixed rays) and the
// marginalization prior are linearized together; the AP's marginal (mean,
// covariance) becomes its persistent-map entry and the AP is eliminated from
// the window prior (Schur complement). From then on the AP's own information
// lives only in the map entry: the unary factors are gone and the window
// prior no longer has an AP block. When the AP is seen again it re-enters
// with the map entry as its only prior. What is lost is the correlation
// between the AP and the poses at the time it left (the window prior keeps
// what the AP told those poses); the re-entering prior is the AP's exact
// marginal, not a second copy of the same bearings.
//
// It owns the table; the window (keyframes, whose bearings it reads, and the
// marginalization prior, from which it removes an AP) is passed in.
#pragma once

#include <ceres/covariance.h>
#include <ceres/loss_function.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "viwid/estimator/ap_initializer.h"
#include "viwid/estimator/measurement_model.h"
#include "viwid/estimator/options.h"
#include "viwid/estimator/tuning.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

class ApLifeCycle {
 public:
  // All must outlive the life cycle (the Smoother's members); `loss` (may be
  // null) is the bearings' robust loss, for the fixed rays at dormancy.
  ApLifeCycle(const EstimatorOptions& options, const EstimatorTuning& tuning,
              const MeasurementModel& model, const ceres::LossFunction* loss)
      : options_(options), tuning_(tuning), model_(model), loss_(loss) {}

  // The table, indexed by ApTrack::index. The problem builder and the
  // marginalization write the estimates and the fixed rays in place.
  std::vector<ApTrack>& tracks() { return aps_; }
  const std::vector<ApTrack>& tracks() const { return aps_; }
  uint32_t NumActive() const;

  // The slot of AP `id`, created (first seen at t_ns) when new. A full table
  // (options.max_aps) evicts a buffering entry for it: its bearings leave the
  // window's keyframes and *evicted is set, so that the caller drops its own
  // references to the slot. −1 with *reject when no entry can give way.
  int FindOrCreate(const std::string& id, int64_t t_ns, Window* window, InputResult* reject,
                   bool* evicted);
  // A bearing of slot `index` arrived (the eviction's recency).
  void MarkHeard(int index) { aps_[index].heard_seq = ++bearings_heard_; }

  // Initialization from the RSSI peak (options.ap_init kRssiPeak): whether
  // the AP takes RSSI samples, and one sample at the body's world position.
  bool InitializesFromRssi(const ApTrack& ap) const;
  void AddRssiSample(ApTrack* ap, int64_t t_ns, double rssi_dbm,
                     const Eigen::Vector3d& world_position);
  // Triangulation of buffering APs (options.ap_init kTriangulation) and the
  // relocation recheck of immature ones, each position confirmed over
  // tuning.triangulation_confirm_s before it is taken. The window must not
  // be empty.
  void TryInitialize(Window* window);
  // Maturity, demotion and the divergence guard, after a solve.
  void UpdateMaturity(Window* window);
  // Active APs unseen since now_ns − ap_dormant_after_s and without a bearing
  // in the window become dormant (see above).
  void UpdateDormancy(int64_t now_ns, Window* window);

  // The persistent map: every entry as it is (ApEstimate), and a loaded
  // entry into slot `index` (the live estimate of an active AP wins).
  std::vector<ApEstimate> Map() const;
  void LoadMapEntry(int index, const ApEstimate& e);

  // The active APs' covariances from the window problem, computed on demand
  // (ApMap, Reset): whether they are current, the blocks to compute, and the
  // result read into the tracks (which makes them current).
  bool covariances_current() const { return covariances_current_; }
  void InvalidateCovariances() { covariances_current_ = false; }
  std::vector<const double*> CovarianceBlocks() const;
  void ReadCovariances(const ceres::Covariance& covariance);
  void MarkCovariancesCurrent() { covariances_current_ = true; }

  // Keeping the map (keep_map): placed APs become dormant with their
  // position and covariance as their map prior, buffering ones forget their
  // rays; else the table is emptied.
  void Reset(bool keep_map);

  uint64_t evicted() const { return evicted_; }
  uint64_t demoted() const { return demoted_; }
  uint64_t relocated() const { return relocated_; }

 private:
  // Empties slot `index` (a buffering AP) for reuse, with its bearings in
  // the window (ap_eviction.cc).
  void Evict(int index, Window* window);
  void Initialize(ApTrack* ap, const Eigen::Vector2d& xy, double prior_sigma_m, int64_t t_ns);
  std::vector<Ray2> CollectRays(const ApTrack& ap, const Window& window) const;
  // The triangulation's options for this AP (also used by AmbiguityDecided,
  // which must judge with the same σ and margin).
  TriangulationOptions TriangulationOptionsFor(const ApTrack& ap) const;
  // Linear arrays: no other point explains the AP's rays nearly as well.
  bool AmbiguityDecided(const ApTrack& ap, const Window& window) const;
  // Removes an AP (and its bias) from the marginalization prior by
  // marginalizing it out (its information on the other blocks stays).
  void RemoveFromPrior(const ApTrack& ap, Window* window);

  const EstimatorOptions& options_;
  const EstimatorTuning& tuning_;
  const MeasurementModel& model_;
  const ceres::LossFunction* loss_;

  std::vector<ApTrack> aps_;
  std::map<std::string, int> ap_index_;
  uint64_t bearings_heard_ = 0;  // bearings that found an AP slot (ApTrack::heard_seq)
  bool covariances_current_ = false;
  uint64_t evicted_ = 0;
  uint64_t demoted_ = 0;
  uint64_t relocated_ = 0;
};

}  // namespace viwid::est
