// The window policy (window_policy.h): keyframe spacing and window length.
#include "viwid/estimator/window_policy.h"

#include <algorithm>

namespace viwid::est {

bool WindowPolicy::KeyframeDue(const Keyframe& newest, const OdometrySample& s) const {
  const Keyframe& kf = newest;
  if (1e-9 * static_cast<double>(s.t_ns - kf.t_ns) >= options_.keyframe_interval_s) return true;
  const Eigen::Isometry3d d = kf.odom_T_body.inverse() * s.odom_T_body;
  if (d.translation().norm() >= options_.keyframe_translation_m) return true;
  return Eigen::AngleAxisd(d.linear()).angle() >= options_.keyframe_rotation_rad;
}

bool WindowPolicy::WindowTooLong(const std::deque<Keyframe>& keyframes, size_t first) const {
  const size_t n = keyframes.size() - std::min(first, keyframes.size());
  if (n <= 2) return false;
  const double span = 1e-9 * static_cast<double>(keyframes.back().t_ns - keyframes[first].t_ns);
  return span > options_.window_s || (options_.max_keyframes > 0 && n > options_.max_keyframes);
}

}  // namespace viwid::est
