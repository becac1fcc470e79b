// The marginalization prior's keys resolved to blocks (prior_blocks.h).
#include "viwid/estimator/prior_blocks.h"

#include <glog/logging.h>

#include <algorithm>

namespace viwid::est {

BlockRef RefFor(const BlockKey& key, Window* window, std::vector<ApTrack>* aps) {
  switch (key.kind) {
    case BlockKind::kPose: {
      auto it = std::find_if(window->keyframes.begin(), window->keyframes.end(),
                             [&](const Keyframe& k) { return k.id == key.id; });
      CHECK(it != window->keyframes.end()) << "a prior block refers to a pose outside the window";
      return {key, BlockType::kPose, 7, it->x.data()};
    }
    case BlockKind::kAp:
      return {key, BlockType::kEuclidean, 3, aps->at(key.id).x.data()};
    case BlockKind::kBias:
      return {key, BlockType::kEuclidean, 1, &aps->at(key.id).bias};
    case BlockKind::kOther:
      break;
  }
  LOG(FATAL) << "unknown block kind";
  return {};
}

std::vector<BlockRef> PriorBlocks(Window* window, std::vector<ApTrack>* aps,
                                  bool first_estimate_jacobians) {
  const MarginalPrior& prior = window->prior;
  std::vector<BlockRef> blocks;
  blocks.reserve(prior.keys.size());
  for (size_t i = 0; i < prior.keys.size(); ++i) {
    blocks.push_back(RefFor(prior.keys[i], window, aps));
    // First-estimate Jacobians: every factor on a block already in the prior
    // is linearized where the prior was.
    if (first_estimate_jacobians) blocks.back().linearization = prior.linearization_point[i].data();
  }
  return blocks;
}

}  // namespace viwid::est
