// A live self-check of the array configuration from the robot's own turns.
//
// Physics: an AP is fixed in the world. When the robot turns by dpsi (yaw,
// counter-clockwise positive) and barely moves, the AP's bearing in the body
// frame turns by -dpsi. A wrong configuration breaks that in a recognisable
// way:
//   - the bearings turn WITH the robot (ratio near -1): a mirrored antenna
//     order (the layout listed clockwise), an array mounted upside down
//     without mount_roll_rad, or conjugated CSI (the phase sign);
//   - they turn the right way by the wrong amount: wrong spacing or size of
//     the geometry (or heavy multipath at that AP);
//   - they do not follow the turns at all: the antenna order does not match
//     the CSI's rows (scrambled bearings).
// A cyclic shift of a square's order rotates every bearing by a constant and
// passes this check; only `viwid calibrate --detect-layout` with known
// bearings sees it.
//
// Fed with odometry (yaw, position) and bearings (time, AP, azimuth in the
// array frame); each bearing is compared with an earlier bearing of the same
// AP from at most max_turn_s before, over which the yaw changed by at least
// min_turn_rad while the robot moved at most max_translation_m (so the
// bearing change from moving past the AP stays small). Front/back ambiguous
// bearings (linear arrays) are not used: their mirror turns the other way.
//
// Plain C++/Eigen; bounded memory (per-AP sample rings, a fixed number of
// APs, an odometry history of a few seconds). One thread.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "viwid/estimator/types.h"

namespace viwid::est {

struct TurnConsistencyOptions {
  double min_turn_rad = 0.5236;      // 30 deg of yaw make a turn
  double max_turn_rad = 2.0944;      // at most 120 deg (bearing changes stay unambiguous)
  double max_turn_s = 4.0;           // within this time
  double max_translation_m = 0.5;    // while moving at most this far
  int min_turns = 8;                 // turns of an AP before it gets a verdict
  int min_turns_overall = 24;        // turns of all APs before the overall verdict
  size_t max_turns_per_ap = 200;     // newest turns kept per AP
  size_t max_aps = 256;              // APs followed (the longest silent one leaves)
  // Verdicts from the median of (bearing change / -yaw change) over the
  // turns: within this of 1 consistent, of -1 moves with the yaw.
  double ratio_tolerance = 0.25;
  // Reported only (TurnConsistencyFigures::agreeing): a turn agrees when
  // |bearing change + yaw change| is within this fraction of the yaw change.
  double agree_fraction_of_turn = 0.3;
};

enum class TurnVerdict {
  kNotEnoughTurns,  // fewer than min_turns so far
  kConsistent,      // bearings turn against the yaw by the same angle
  kMovesWithYaw,    // they turn with it: mirrored order, upside-down mount, or sign
  kWrongAmount,     // right direction, wrong angle: spacing / geometry size
  kInconsistent,    // they do not follow the turns: antenna order
};
const char* ToString(TurnVerdict v);
// One sentence naming the likely cause of a verdict ("" for consistent / not enough).
const char* LikelyCause(TurnVerdict v);

struct TurnConsistencyFigures {
  std::string ap_id;             // "" for the overall figures
  int turns = 0;                 // turns compared (kept ones)
  double median_ratio = 0.0;     // bearing change / -(yaw change); 1 = correct
  double agreeing = 0.0;         // share of turns within agree_fraction_of_turn
  double median_residual_rad = 0.0;  // |bearing change + yaw change|
  TurnVerdict verdict = TurnVerdict::kNotEnoughTurns;
};

struct TurnConsistencyReport {
  TurnConsistencyFigures overall;              // every AP's turns pooled
  std::vector<TurnConsistencyFigures> aps;     // by ap_id
  uint64_t ambiguous_bearings_skipped = 0;
};

class TurnConsistency {
 public:
  // body_R_array: the array's mounting rotation (bearings are turned into
  // the body frame with it, so a correctly configured mount passes).
  explicit TurnConsistency(TurnConsistencyOptions options = {},
                           const Eigen::Matrix3d& body_R_array = Eigen::Matrix3d::Identity());

  // Odometry in time order (older samples than the newest are ignored).
  void AddOdometry(const OdometrySample& sample);
  // A bearing at or before the newest odometry (the daemon releases bearings
  // only once odometry has passed them); others are ignored.
  void AddBearing(const BearingMeasurement& bearing);

  TurnConsistencyReport Report() const;
  // Turns compared since construction (a cheap "is a new report due?" test).
  uint64_t turns_seen() const { return turns_seen_; }
  uint64_t ambiguous_bearings_skipped() const { return ambiguous_skipped_; }
  size_t odometry_history() const { return odometry_.size(); }  // bounded (tests)
  void Reset();

 private:
  struct OdomPoint {
    int64_t t_ns;
    double yaw;  // unwrapped
    Eigen::Vector2d xy;
  };
  struct Seen {  // one bearing of an AP, with the robot's state at its time
    int64_t t_ns;
    double azimuth_body;
    double yaw;
    Eigen::Vector2d xy;
  };
  struct Turn {
    double bearing_change;  // wrapped
    double yaw_change;
  };
  struct ApTrack {
    std::deque<Seen> recent;  // within max_turn_s of the newest
    std::deque<Turn> turns;
    int64_t last_t_ns = 0;
  };

  bool StateAt(int64_t t_ns, double* yaw, Eigen::Vector2d* xy) const;
  TurnConsistencyFigures Figures(const std::vector<Turn>& turns, int min_turns) const;

  TurnConsistencyOptions options_;
  Eigen::Matrix3d body_R_array_;
  std::deque<OdomPoint> odometry_;
  std::map<std::string, ApTrack> aps_;
  uint64_t ambiguous_skipped_ = 0;
  uint64_t turns_seen_ = 0;
};

}  // namespace viwid::est
