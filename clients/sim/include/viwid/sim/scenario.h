// Scenario simulator: a robot driving through an office with WiFi APs, with
// ground truth, drifting odometry, and bearings whose errors follow the
// measured statistics of real WiFi bearings (DESIGN §6).
//
// Plain C++17/Eigen, no protobuf, no ZeroMQ. The `viwid simulate` tool turns a
// SimulatedRun into a recording; the estimator's tests and benchmarks use it
// directly. docs/simulator.md documents every model and its calibration.
//
// Conventions (DESIGN §3): SI units, int64 nanosecond timestamps, body frame
// x forward / y left / z up. The world frame is the building frame (floor in
// [0, width] x [0, depth], z up, z = 0 on the floor). The odometry frame
// coincides with the world frame at the first pose: odometry[0].odom_T_body ==
// truth[0].world_T_body. A bearing is the azimuth of R_arrayᵀ(x_ap − t_array)
// (AP direction in the ARRAY frame, counter-clockwise from the array's +x),
// wrapped to (−π, π].
//
// Everything is deterministic for a seed; each component (path, odometry,
// bearings, RSSI) draws from its own stream derived from the seed, so changing
// e.g. the odometry kind leaves the path and the bearings unchanged.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "viwid/sim/floor_plan.h"
#include "viwid/sim/trajectory.h"

namespace viwid::sim {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class OdometryKind {
  kPerfect,    // odometry == truth
  kVioLike,    // slow yaw random walk, small scale error, translation random walk
  kWheelLike,  // ~2% drift: scale error, yaw error per metre and per radian turned
};
enum class ArrayKind {
  kSquare,  // 4 antennas on a 19 mm square: full circle, no ambiguity
  kLinear,  // uniform linear array along the array's y axis: θ vs π − θ ambiguous
};
enum class PathKind {
  kOffice,         // corridors + rooms graph, loops with revisits, room visits
  kRectangleLoop,  // laps around the floor's outer corridor (simple, for tests)
};

const char* ToString(OdometryKind k);
const char* ToString(ArrayKind k);
const char* ToString(PathKind k);

// One access point. id is a MAC-like string ("02:00:00:00:00:01").
struct ApSpec {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
};

struct PathSpec {
  PathKind kind = PathKind::kOffice;
  double speed_mps = 0.3;                 // cruise speed
  double accel_mps2 = 0.25;               // speed ramps at stops
  double turn_radius_m = 0.6;             // fillet radius at moderate corners
  double yaw_rate_radps = 0.5;            // in-place rotation rate
  double in_place_turn_above_rad = 1.95;  // corners sharper than this: stop and rotate
  double spin_probability = 0.06;         // per waypoint: stop and add a full 360° rotation
  double room_visit_probability = 0.35;   // at each door passed: enter the room
  double pause_probability = 0.03;        // per waypoint: stand still for pause_s
  double pause_s = 4.0;
};

// VIO-like drift (gravity-aligned: roll/pitch do not drift). Zero here (no
// drift); OdometrySpec starts from the calibrated CalibratedVio().
struct VioOdometrySpec {
  double yaw_random_walk_rad_per_sqrt_s = 0.0;        // heading error random walk
  double yaw_rate_bias_rad_per_s = 0.0;               // constant heading drift rate
  double scale_error = 0.0;                           // translation scale error (fraction)
  double translation_random_walk_m_per_sqrt_m = 0.0;  // x/y, per sqrt(metre travelled)
  double z_random_walk_m_per_sqrt_m = 0.0;
};

// Wheel-encoder drift of a differential-drive robot (planar). Zero here;
// OdometrySpec starts from the calibrated CalibratedWheel().
struct WheelOdometrySpec {
  double scale_error = 0.0;                   // wheel radius error: distance scale (fraction)
  double wheelbase_error = 0.0;               // yaw scale error: rad of error per rad turned
  double yaw_error_per_m = 0.0;               // systematic curvature from unequal wheels, rad/m
  double translation_noise_per_sqrt_m = 0.0;  // random, m per sqrt(m)
  double yaw_noise_per_sqrt_m = 0.0;          // random, rad per sqrt(m)
  double yaw_noise_per_sqrt_rad = 0.0;        // random, rad per sqrt(rad turned)
};

struct OdometrySpec {
  OdometryKind kind = OdometryKind::kVioLike;
  double rate_hz = 20.0;  // also the rate of the truth poses; daemon benchmarks use 100
  VioOdometrySpec vio = CalibratedVio();
  WheelOdometrySpec wheel = CalibratedWheel();
  // Attach a per-sample increment covariance consistent with the drift model
  // (docs/simulator.md §odometry). Systematic errors (scale, biases) are
  // expressed as if they decorrelated every systematic_correlation_s.
  bool emit_covariance = true;
  double systematic_correlation_s = 10.0;

  static VioOdometrySpec CalibratedVio();
  static WheelOdometrySpec CalibratedWheel();
};

struct ArraySpec {
  ArrayKind kind = ArrayKind::kSquare;
  // array frame -> body frame. Default: centred, facing forward, 0.4 m above
  // the floor (the body frame is on the floor).
  Eigen::Isometry3d body_T_array = DefaultMount();
  static Eigen::Isometry3d DefaultMount();
};

// Generative bearing-error model (docs/simulator.md §bearings):
//   error = per-AP bias + AR(1) core + [bad stretch: slowly varying large offset]
//           + [linear array: end-fire degradation, mirrored reports].
// Good/bad is a semi-Markov process: good durations exponential, bad durations
// log-normal (median, sigma of log) capped. A bad stretch's offset has a drawn
// magnitude; with probability reflection_fraction it points towards a
// reflection (image source of the AP in a wall) and follows it as the robot
// moves; it also random-walks and carries extra white noise.
struct BearingErrorSpec {
  double update_rate_min_hz = 11.0;  // per AP rate drawn uniformly in [min, max]
  double update_rate_max_hz = 14.0;
  double update_jitter = 0.25;  // interval = 1/rate * (1 ± jitter), uniform
  double bias_min_rad = 0.0;    // |per-AP bias| uniform in [min, max], random sign
  double bias_max_rad = 0.0;
  double core_sigma_rad = 0.0;  // stationary σ of the AR(1) core
  double core_rho = 0.0;        // AR(1) coefficient between successive updates
  double good_mean_s = 0.0;     // mean duration of a good stretch
  double bad_median_s = 0.0;    // bad-stretch duration: log-normal median
  double bad_log_sigma = 0.0;   //   and σ of its log
  double bad_max_s = 12.0;      //   capped
  // Offset magnitude of a stretch: log-normal (median, σ of log), or with
  // probability wild_fraction uniform in [wild_min, wild_max] (a reflection
  // from behind); random sign.
  double bad_offset_median_rad = 0.0;
  double bad_offset_log_sigma = 0.0;
  double bad_wild_fraction = 0.0;
  double bad_wild_min_rad = 1.57;
  double bad_wild_max_rad = 3.14;
  // Share of stretches that follow a reflection: the wall whose image
  // direction is nearest the drawn magnitude gives the direction (and its
  // evolution as the robot moves), scaled by β = magnitude / |image offset|
  // clamped to [0.3, 1].
  double reflection_fraction = 0.0;
  double bad_drift_rad_per_sqrt_s = 0.0;  // random-walk of the offset inside a stretch
  double bad_noise_rad = 0.0;             // extra white noise per update inside a stretch
  // Linear arrays only (angles of the front-folded true azimuth from broadside).
  double linear_degrade_start_rad = 1.05;     // 60°: degradation starts
  double linear_degrade_max_sigma_rad = 0.0;  // σ of the extra error at end-fire (90°)
  double linear_degrade_power = 2.0;          // σ grows as ((|θ|−start)/(90°−start))^power
  double linear_degrade_rho = 0.9;            // AR(1) of the extra error
  double linear_mirror_start_rad = 1.05;      // 60°: mirrored reports possible beyond
  // Share of the APs (at least one when > 0) whose bearings mirror: DESIGN §6
  // saw one AP of four report π − θ beyond 60°.
  double linear_mirror_ap_fraction = 0.25;
  double linear_mirror_probability = 0.0;  // per update beyond start: enter a mirror run
  double linear_mirror_mean_s = 1.0;       // mean duration of a mirror run

  // Calibrated defaults per array kind. The base process is the same for
  // both; a linear array adds its end-fire degradation and mirrored reports
  // on top (docs/simulator.md explains why its aggregate is then worse).
  static BearingErrorSpec ForArray(ArrayKind kind);
};

// RSSI = p0 − 10·n·log10(d) − walls·wall_loss − nlos_loss + shadowing + fading.
struct RssiSpec {
  double p0_dbm = -36.0;  // at 1 m
  double path_loss_exponent = 2.0;
  double wall_loss_db = 3.5;        // per interior wall crossed (2D)
  double shadowing_sigma_db = 4.0;  // spatially correlated field per AP
  double shadowing_length_m = 2.0;  // its correlation length
  double fading_sigma_db = 2.0;     // independent per bearing update
  double min_report_dbm = -65.0;    // bearings only where RSSI ≥ this (frontend filter)
};

// Random NLOS stretches (a person, a cart, a door) on top of the walls.
struct NlosSpec {
  double rate_per_min = 0.6;  // per AP
  double median_s = 4.0;      // log-normal duration
  double log_sigma = 0.7;
  double extra_loss_db = 8.0;          // RSSI drop during the stretch
  double bad_rate_factor = 4.0;        // bad stretches start this much more often
  double wall_bad_rate_factor = 1.25;  // per wall crossed, multiplicative
};

struct ScenarioConfig {
  std::string name = "custom";
  FloorSpec floor;
  // APs; when empty, num_aps are placed on a grid (~one per 10 m) at heights
  // uniform in [ap_height_min_m, ap_height_max_m].
  std::vector<ApSpec> aps;
  int num_aps = 4;
  double ap_height_min_m = 2.5;
  double ap_height_max_m = 3.0;
  PathSpec path;
  double duration_s = 1380.0;
  OdometrySpec odometry;
  ArraySpec array;
  BearingErrorSpec bearing = BearingErrorSpec::ForArray(ArrayKind::kSquare);
  RssiSpec rssi;
  NlosSpec nlos;
  uint64_t seed = 1;
  int64_t start_time_ns = 1'700'000'000'000'000'000;  // sensor-time epoch of the run

  // Sets the array kind and its calibrated bearing-error model.
  void SetArray(ArrayKind kind);
};

// The office of the paper's data set: 20 × 25 m, corridors and rooms, 4 APs
// near the ceiling (2.6–2.9 m), ~400 m in ~23 min (duration_s = 1380), loops
// and revisits, square array 0.4 m above the floor.
ScenarioConfig OfficeScenario(OdometryKind kind, double duration_s = 1380.0, uint64_t seed = 1);
// The same office for 3 hours (DESIGN §7's long run).
ScenarioConfig LongOfficeScenario(OdometryKind kind, uint64_t seed = 1);

struct TruthPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
};

struct OdometrySample {
  int64_t t_ns = 0;
  Eigen::Isometry3d odom_T_body = Eigen::Isometry3d::Identity();
  // Covariance of the increment since the previous sample, in the previous
  // body frame, order (x, y, z, rot_x, rot_y, rot_z) — as viwid::est expects.
  // Unset for the first sample and when OdometrySpec::emit_covariance is false.
  std::optional<Matrix6d> increment_covariance;
};

struct SimulatedBearing {
  int64_t t_ns = 0;
  int ap_index = 0;  // into SimulatedRun::aps
  std::string ap_id;
  double azimuth_rad = 0.0;  // as the robot reports it, array frame, (−π, π]
  double rssi_dbm = 0.0;
  bool front_back_ambiguous = false;  // linear array: the truth may be π − azimuth
  // Diagnostics (not available on a real robot).
  double true_azimuth_rad = 0.0;  // exact, full circle
  // What an error-free array reports: the true azimuth for a square array,
  // the cone angle (ConeAngleInArray: the truth folded into the front half
  // [−π/2, π/2] and compressed towards broadside by the AP's elevation) for
  // a linear array (how DESIGN §6 measures linear arrays).
  double reference_rad = 0.0;
  // Reported minus reference, wrapped.
  double error_rad = 0.0;
  bool in_bad_stretch = false;
  bool nlos = false;      // a random NLOS stretch is active
  int walls_crossed = 0;  // interior walls between array and AP
  bool mirrored = false;  // linear array reported the mirrored branch
};

struct TimeInterval {
  int64_t start_ns = 0;
  int64_t end_ns = 0;
};

struct SimulatedAp {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double bias_rad = 0.0;           // the drawn constant bias
  double update_rate_hz = 0.0;     // the drawn update rate
  bool mirror_prone = false;       // linear array: this AP's bearings may mirror
  std::vector<TimeInterval> nlos;  // this AP's random NLOS stretches
};

struct SimulatedRun {
  ScenarioConfig config;
  FloorPlan floor;
  Trajectory trajectory;  // truth at any time: trajectory.PoseAt(t_ns)
  Eigen::Isometry3d body_T_array = Eigen::Isometry3d::Identity();
  std::vector<SimulatedAp> aps;
  std::vector<TruthPose> truth;            // at the odometry rate
  std::vector<OdometrySample> odometry;    // same timestamps as truth
  std::vector<SimulatedBearing> bearings;  // all APs, sorted by time
};

// Runs the scenario. Throws std::invalid_argument on an unusable
// configuration (non-positive duration/rate/speed, floor too small, ...).
SimulatedRun Simulate(const ScenarioConfig& config);

// Azimuth of a world point in the array frame: atan2 of R_arrayᵀ(p − t_array)
// projected into the array's x-y plane, wrapped to (−π, π].
double AzimuthInArray(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& point_world);
// What an error-free linear array along the array's y axis reports for a
// world point: the cone angle from broadside, asin(p_y / |p|) ∈ [−π/2, π/2]
// with p = R_arrayᵀ(point − t_array). A linear array measures the phase
// progression along its axis, i.e. cos(elevation)·sin(azimuth): an AP
// above the array is reported nearer broadside than its azimuth (the
// physics of the CSI path, channel_sim.h, and of real arrays). Equals
// FoldFront(AzimuthInArray(...)) for a point at the array's height.
double ConeAngleInArray(const Eigen::Isometry3d& world_T_array, const Eigen::Vector3d& point_world);
// Wraps an angle to (−π, π].
double WrapAngle(double a);
// Folds an azimuth into the front half [−π/2, π/2] (θ -> π − θ behind).
double FoldFront(double a);

}  // namespace viwid::sim
