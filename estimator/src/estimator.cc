#include "viwid/estimator/estimator.h"

#include "viwid/estimator/smoother.h"

namespace viwid::est {

const char* ToString(InputResult r) {
  switch (r) {
    case InputResult::kAccepted: return "accepted";
    case InputResult::kBuffered: return "buffered";
    case InputResult::kRejectedOutOfOrder: return "out_of_order";
    case InputResult::kRejectedNoOdometry: return "no_odometry";
    case InputResult::kRejectedGated: return "gated";
    case InputResult::kRejectedTooManyAps: return "too_many_aps";
    case InputResult::kRejectedInvalid: return "invalid";
    case InputResult::kRejectedLowRssi: return "low_rssi";
  }
  return "unknown";
}

class Estimator::Impl : public Smoother {
 public:
  using Smoother::Smoother;
};

Estimator::Estimator(const EstimatorOptions& options)
    : impl_(std::make_unique<Impl>(options, EstimatorTuning())) {}
Estimator::Estimator(const EstimatorOptions& options, const EstimatorTuning& tuning)
    : impl_(std::make_unique<Impl>(options, tuning)) {}
Estimator::~Estimator() = default;

PoseOutput Estimator::AddOdometry(const OdometrySample& sample, InputResult* result) {
  return impl_->AddOdometry(sample, result);
}
InputResult Estimator::AddBearing(const BearingMeasurement& bearing) {
  return impl_->AddBearing(bearing);
}
Eigen::Isometry3d Estimator::MapToOdom() const { return impl_->MapToOdom(); }
PoseOutput Estimator::CorrectedPose(const OdometrySample& sample) const {
  return impl_->CorrectedPose(sample);
}
std::vector<std::pair<int64_t, Eigen::Isometry3d>> Estimator::WindowPoses() const {
  return impl_->WindowPoses();
}
std::vector<ApEstimate> Estimator::ApMap() const { return impl_->ApMap(); }
void Estimator::LoadApMap(const std::vector<ApEstimate>& aps) { impl_->LoadApMap(aps); }
void Estimator::Reset(bool keep_map) { impl_->Reset(keep_map); }
EstimatorStats Estimator::Stats() const { return impl_->Stats(); }
const EstimatorOptions& Estimator::options() const { return impl_->options(); }
const Smoother& Estimator::smoother() const { return *impl_; }
void Estimator::SolveFully(int max_iterations) { impl_->Solve(max_iterations); }

}  // namespace viwid::est
