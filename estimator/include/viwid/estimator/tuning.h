// Internal tunables of the smoother that the daemon's configuration does not
// expose (the defaults are the measured choices, docs/estimator.md). Tests and
// benchmarks set them to probe the design, e.g. the authors' configuration.
#pragma once

#include "viwid/estimator/ap_initializer.h"
#include "viwid/estimator/prior_place_history.h"

namespace viwid::est {

struct EstimatorTuning {
  // Gauge: the first pose's anchor (σ in m and rad). Not infinitely stiff so
  // that the prior's eigen-threshold never confuses it with noise.
  double anchor_sigma = 1e-3;
  // The vertical prior's σ (factors/vertical_factor.h). It agrees with the
  // relative odometry factors by construction, so its stiffness is not a
  // trade-off; it stays above the anchor's σ so that the prior's
  // eigen-threshold keeps it.
  double vertical_z_sigma_m = 0.01;
  double vertical_tilt_sigma_rad = 0.003;
  // VerticalModel::kGround: σ of an odometry factor's translation along the
  // first keyframe's body z, whose measurement is replaced by 0 (a wheel on
  // the floor does not move along the body's z; what the odometry reports
  // there is its drift).
  double ground_body_z_sigma_m = 0.002;
  // AP maturity: an AP's bearings enter the marginalization prior only once
  // its horizontal σ (from its ray geometry, σ inflated as below) is below
  // this and it has this many observations; until then a marginalized
  // keyframe's bearings to it become fixed-pose rays. 0 = mature at once
  // (the authors' behaviour).
  double maturity_sigma_m = 0.5;
  int maturity_min_observations = 15;
  double maturity_min_age_s = 10.0;        // and this long after initialization
  double maturity_min_inlier_share = 0.7;  // of its rays within 2σ of the estimate
  double demote_below_inlier_share = 0.4;  // a mature AP is demoted below this
  // APs seen with ambiguous (linear-array) bearings: the σ bound instead of
  // maturity_sigma_m (0 = the same), and maturity only once no other point
  // explains the rays nearly as well (TriangulationOptions::
  // ambiguous_min_margin). Fewer of a linear array's rays are informative,
  // so the σ bound is looser; the margin keeps ghosts out. Measured over
  // seeds 1–4 (docs/estimator.md): 0.5 → 0.7 m together with the decided
  // ambiguity at maturity takes the online median from 0.43 to 0.37 m (on
  // the simulator's earlier, unpaired linear-array draws; docs/estimator.md).
  double maturity_sigma_ambiguous_m = 0.7;
  // Ambiguous (linear-array) rays whose σ the end-fire factor (below) would
  // multiply by more than this, by the report or by the estimate, are left
  // out of the maturity/demotion counts: their huge σ makes them "agree"
  // with any estimate, which let ghosts mature. 0 = count every ray.
  double maturity_max_endfire_factor = 2.0;
  // Window bearings of a linear array (ambiguous) to an immature AP enter
  // as rays from the pose's current estimate: they place the AP but do not
  // move the pose, so an AP still in a wrong basin does not turn the
  // trajectory towards it.
  bool immature_ambiguous_rays_hold_pose = true;
  // Marginalization with first-estimate Jacobians (FEJ): a block already in
  // the prior keeps the prior's linearization point and every factor later
  // marginalized onto it is linearized there (its current residual carried to
  // that point), so the prior's information on the global rotation stays
  // exactly constant. Off: measured on the 3-hour office run
  // (viwid_bench_estimator_trace, docs/estimator.md "Long runs") it does not
  // stop the map's slow rotation and the stale AP linearization points cost
  // accuracy (whole-run median 0.36 -> 0.48 m). Kept as a diagnostic.
  // Limitation: an ambiguous (max-mixture) bearing may pick a different
  // branch at the first estimate than at the current one, so its carried
  // residual is then off; not handled (linear arrays with FEJ on).
  bool first_estimate_jacobians = false;
  // Bearings whose whitened residual exceeds this at marginalization time do
  // not enter the prior at all (the others enter with frozen robust weights).
  double prior_inlier_sigmas = 3.0;
  // A mature AP's bearing enters the prior with σ·√(1 + k), k its earlier
  // prior bearings within radius_m over the last memory_s
  // (prior_place_history.h). Measured on the multi-start sets of both
  // sources (docs/estimator.md, "Repeated places in the prior"): the median
  // of the runs' medians 0.57 → 0.51 m (validation, 12 runs) and 0.50 →
  // 0.45 m (simulator, 32 runs); radii 0.25–2 m and memories 10–60 s are
  // all better than off in that median. Its cost is some of the map's
  // heading hold (16 VIO seeds: yaw 1.22 → 1.36°). radius_m 0 = off.
  PriorPlaceOptions prior_places;
  // Gate at insertion: refuse a bearing to a mature AP when |residual| >
  // gate_rad + gate_prediction_sigmas · σ_prediction (AP σ over range).
  double gate_prediction_sigmas = 3.0;
  // σ used for the ray-geometry information is bearing σ × this (successive
  // thinned bearings are still correlated).
  double ray_sigma_inflation = 1.5;
  // Linear arrays (ambiguous bearings) degrade towards end-fire (DESIGN §6:
  // beyond 75° most errors exceed 45°, and the error pulls the report towards
  // broadside, so the report alone does not reveal it). σ is multiplied by
  // 1 + endfire_gain·((a − endfire_start_rad)/(π/2 − endfire_start_rad))² for
  // a = max(|folded prediction|, |folded report|) beyond the start.
  // Measured on the simulator's linear array with a known map: (46°, ×101 at
  // end-fire) takes the error from 1.57× to 1.3× the square array's.
  double endfire_start_rad = 0.8;  // 46°
  double endfire_gain = 100.0;
  // Fixed-pose rays: pose uncertainty folded into σ, and the per-AP cap.
  double fixed_ray_position_sigma_m = 0.15;
  double fixed_ray_yaw_sigma_rad = 0.01;
  // Per-ray pose term from the pose's marginal covariance just before it
  // leaves the window (ceres::Covariance on the window problem,
  // fixed_ray_sigma.h), times fixed_ray_marginal_scale; the constants above
  // are then its floor and the fallback when the covariance cannot be
  // computed. Off: measured over seeds 1–8 (docs/estimator.md, "Fixed-ray σ
  // from the pose marginal") it does not help — VIO/square 0.35 / 0.67 m
  // with 48 rays (constants 0.35 / 0.68), 0.34 / 0.65 m with 8 (constants
  // 0.31 / 0.63, worst seed 0.46 → 0.62 m), VIO/linear 0.38 / 0.71 m
  // (0.37 / 0.66; both on the earlier unpaired draws), EstimatorSmoke unchanged (its poses are
  // known better than the floor) — and it costs ~20% more CPU per run (one covariance per
  // marginalized keyframe seeing an AP not yet mature). The marginal yaw σ
  // is 1–2° and position σ 0.1–0.6 m, small against the 0.17 rad bearing σ;
  // the frozen pose errors are common to many rays, which a per-ray σ
  // cannot express (scaling it ×8 or ×48 was worse: 0.38 m).
  bool fixed_ray_sigma_from_marginal = false;
  double fixed_ray_marginal_scale = 1.0;
  int max_fixed_rays_per_ap = 48;
  // A mature AP keeps at most this many (the most spread). A fixed ray's
  // pose is frozen at its estimate when it left the window, often before the
  // AP was mapped well (that time's heading/position error is in it, not in
  // its σ). Measured over seeds 1–8 (VIO/square, docs/estimator.md): 8 makes
  // every seed better than odometry (worst seed 0.62 → 0.46 m with ≤ 5
  // iterations) and saves ~320 residual blocks at 8 APs, but it fails
  // EstimatorSmoke (circle with unmodelled yaw drift: APs 0.7–0.8 m off) and
  // regressed wheel odometry at 10 iterations, so the default keeps all.
  // σ from the poses' marginals (fixed_ray_sigma_from_marginal) does not
  // change this: 8 rays then 0.34 / 0.65 m, the smoke test as before.
  int max_fixed_rays_mature = 48;
  double fixed_ray_min_spacing_m = 0.5;
  // Horizontal prior on a newly initialized AP: the RSSI-peak estimate's
  // honest σ; triangulation adds none (its rays become factors themselves,
  // a prior from them would count them twice). <0: no prior.
  double rssi_init_sigma_m = 3.0;
  // Prior σ on any new AP's x/y in addition (0 = none). The authors: 1 m.
  double ap_xy_prior_sigma_m = 0.0;
  // Solver: Ceres linear solver (dense Schur over the AP/pose structure is
  // not used: the problems are small; see docs/estimator.md).
  bool sparse_linear_solver = true;
  // A triangulated position is used only when a second triangulation at
  // least this much later (on the rays then available) lands within
  // confirm_distance_m of it: a ghost made by one correlated bad stretch, or
  // by near-parallel rays ahead of the robot, does not survive the robot
  // moving on.
  double triangulation_confirm_s = 5.0;
  double triangulation_confirm_distance_m = 1.0;
  // An immature AP (never or no longer consistent) is re-triangulated; a
  // confirmed position farther than this from the estimate that explains the
  // rays clearly better (MSAC cost below relocate_score_ratio of the
  // estimate's) replaces it: the optimizer alone does not leave a wrong basin
  // (a mirror image, a reflection).
  double relocate_distance_m = 1.5;
  // Triangulation attempts per AP at most this often (RANSAC is the costly
  // part of an update): buffering APs, and immature ones being re-checked.
  double triangulation_interval_s = 1.0;
  double recheck_interval_s = 3.0;
  double relocate_score_ratio = 0.8;
  // An AP estimate farther than this from every pose and ray origin has run
  // away (seen from one side only): it goes back to buffering.
  double max_ap_range_m = 50.0;
  // Triangulation and RSSI-peak parameters.
  TriangulationOptions triangulation;
  RssiPeakOptions rssi;
  // Batch mode (offline reference): solve after every this many keyframes
  // (the problem grows without bound there; the final SolveFully matters).
  int batch_solve_every_keyframes = 20;
  // Pending bearings waiting for odometry to cover their time, at most.
  int max_pending_bearings = 4096;
  // Keep a log of marginalized bearings and of each keyframe's final
  // fixed-lag estimate when it leaves the window (tests; grows without bound).
  bool log_marginalized_bearings = false;
  bool log_marginalized_poses = false;
};

}  // namespace viwid::est
