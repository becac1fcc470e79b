#include "viwid/csi/array_presets.h"

namespace viwid::csi {
namespace {

// Positions as the hardware's own software lists them, moved so that their
// mean is the array origin (the frontend's convention: bearings are
// directions from the array's centre).
ArrayGeometry Recentred(std::vector<Eigen::Vector2d> positions) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : positions) mean += p;
  mean /= static_cast<double>(positions.size());
  for (auto& p : positions) p -= mean;
  return *ArrayGeometry::Custom(std::move(positions));
}

}  // namespace

ArrayGeometry WirosSquare19mm() {
  return Recentred({{0.0, 0.0}, {0.0, 0.019}, {-0.019, 0.0}, {-0.019, 0.019}});
}

ArrayGeometry WirosLinear26mm() {
  return Recentred({{0.0, 0.0}, {0.0, 0.052}, {0.0, 0.026}, {0.0, 0.078}});
}

ArrayGeometry WirosLinear26mmSequential() {
  return Recentred({{0.0, 0.0}, {0.0, 0.026}, {0.0, 0.052}, {0.0, 0.078}});
}

}  // namespace viwid::csi
