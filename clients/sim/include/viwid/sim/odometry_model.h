// Drifting odometry from ground truth (docs/simulator.md §odometry).
//
// Each truth increment Δ = T_{k-1}⁻¹ T_k (previous body frame) is corrupted
// and the corrupted increments are composed from the first truth pose, so the
// odometry frame coincides with the world at the first pose.
//  - VIO-like: heading error random walk (+ optional constant rate), scale
//    error on translation, x/y/z random walk per sqrt(metre). Roll and pitch do
//    not drift (gravity is observable).
//  - Wheel-like (planar unicycle): forward distance scaled (wheel radius),
//    turned angle scaled (wheel base), yaw error per metre (unequal wheels),
//    random noise per sqrt(m) and sqrt(rad).
#pragma once

#include <cstdint>
#include <vector>

#include "viwid/sim/scenario.h"

namespace viwid::sim {

std::vector<OdometrySample> SimulateOdometry(const std::vector<TruthPose>& truth,
                                             const OdometrySpec& spec, uint64_t seed);

}  // namespace viwid::sim
