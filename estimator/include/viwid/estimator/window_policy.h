// The window policy (fuse's TimeWindowedOptimizer keeps its window the same
// way): when the newest odometry sample becomes a keyframe, and when the
// window holds too much so that its oldest keyframe must be marginalized.
// Pure functions of the options and the keyframes' times and poses, so that
// the policy can change without touching what the window is solved with.
#pragma once

#include <cstddef>
#include <deque>

#include "viwid/estimator/options.h"
#include "viwid/estimator/types.h"
#include "viwid/estimator/window_state.h"

namespace viwid::est {

class WindowPolicy {
 public:
  // `options` must outlive the policy (the Smoother's own copy).
  explicit WindowPolicy(const EstimatorOptions& options) : options_(options) {}

  // Whether sample s is far enough (time, translation or rotation) from the
  // newest keyframe to become a keyframe.
  bool KeyframeDue(const Keyframe& newest, const OdometrySample& s) const;
  // Whether the window is too long with keyframes [first, end): keyframes[first]
  // then leaves next (the marginalization loop). Never fewer than 3 keyframes.
  bool WindowTooLong(const std::deque<Keyframe>& keyframes, size_t first) const;

 private:
  const EstimatorOptions& options_;
};

}  // namespace viwid::est
