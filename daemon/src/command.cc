#include "runtime.h"

namespace viwid::daemon {

bool Command::Begin() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (phase_ != Phase::kPending) return false;
  phase_ = Phase::kRunning;
  return true;
}

void Command::Finish(std::shared_ptr<const v1::ApMap> map, std::string error) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    map_ = std::move(map);
    error_ = std::move(error);
    phase_ = Phase::kDone;
  }
  done_.notify_all();
}

bool Command::Wait(std::chrono::milliseconds timeout, std::string* why) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (done_.wait_for(lock, timeout, [this] { return phase_ == Phase::kDone; })) return true;
  if (phase_ == Phase::kPending) {
    phase_ = Phase::kCancelled;
    *why = "the estimator is busy (a long solve?); the request was not executed, try again";
  } else {
    *why = "the request is still running on the estimator thread; it will complete";
  }
  return false;
}

std::shared_ptr<const v1::ApMap> Command::result_map() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return map_;
}

std::string Command::result_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace viwid::daemon
