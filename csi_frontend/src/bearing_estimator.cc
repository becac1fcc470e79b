#include "viwid/csi/bearing_estimator.h"

#include "viwid/csi/fft2d.h"
#include "viwid/csi/music.h"
#include "viwid/csi/pcab.h"

namespace viwid::csi {

const char* ToString(Algorithm a) {
  switch (a) {
    case Algorithm::kPcab: return "pcab";
    case Algorithm::kFft2d: return "fft2d";
    case Algorithm::kMusic: return "music";
  }
  return "unknown";
}

std::unique_ptr<BearingEstimator> MakeBearingEstimator(Algorithm a, const ArrayGeometry& array,
                                                       const EstimatorOptions& options) {
  switch (a) {
    case Algorithm::kFft2d: return std::make_unique<Fft2dEstimator>(array, options);
    case Algorithm::kMusic: return std::make_unique<MusicEstimator>(array, options);
    case Algorithm::kPcab: break;
  }
  return std::make_unique<PcabEstimator>(array, options);
}

}  // namespace viwid::csi
