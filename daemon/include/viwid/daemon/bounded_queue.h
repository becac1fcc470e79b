// A bounded, thread-safe FIFO between the daemon's threads (DESIGN §8:
// queues are bounded, drops are counted). A full queue refuses the push
// instead of blocking, so a socket loop is never held up by a slow consumer;
// the caller counts the refusal as a drop.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace viwid::daemon {

template <typename T>
class BoundedQueue {
 public:
  // capacity: maximum number of items; max_bytes: maximum sum of the sizes
  // passed to TryPush (0 = no byte bound). Both bound memory under floods.
  explicit BoundedQueue(size_t capacity, size_t max_bytes = 0)
      : capacity_(capacity == 0 ? 1 : capacity), max_bytes_(max_bytes) {}
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  // Appends unless the queue is full (by count or by bytes); never blocks.
  // A low-priority item only gets the first 3/4 of either bound, so under a
  // flood the last quarter stays free for high-priority items; and it does
  // not wake the consumer (unless 64 items are waiting): it is taken with the
  // next high-priority item or at the consumer's Pop timeout. Every wake-up is
  // a context switch, which at hundreds of CSI packets per second is most of
  // the daemon's CPU.
  bool TryPush(T item, size_t bytes = 0, bool low_priority = false) {
    bool wake = true;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const size_t cap = low_priority ? capacity_ - capacity_ / 4 : capacity_;
      const size_t max_bytes = low_priority ? max_bytes_ - max_bytes_ / 4 : max_bytes_;
      if (items_.size() >= cap) return false;
      if (max_bytes != 0 && !items_.empty() && bytes_ + bytes > max_bytes) return false;
      items_.emplace_back(std::move(item), bytes);
      bytes_ += bytes;
      wake = !low_priority || items_.size() >= kWakeBatch;
    }
    if (wake) ready_.notify_one();
    return true;
  }

  // Waits up to `timeout` for an item.
  template <typename Rep, typename Period>
  std::optional<T> Pop(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [this] { return !items_.empty(); })) {
      return std::nullopt;
    }
    return PopLocked();
  }

  std::optional<T> TryPop() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (items_.empty()) return std::nullopt;
    return PopLocked();
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  size_t bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
  }
  size_t capacity() const { return capacity_; }

 private:
  std::optional<T> PopLocked() {
    std::pair<T, size_t> front = std::move(items_.front());
    items_.pop_front();
    bytes_ -= front.second;
    return std::optional<T>(std::move(front.first));
  }

  static constexpr size_t kWakeBatch = 64;
  const size_t capacity_;
  const size_t max_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::pair<T, size_t>> items_;
  size_t bytes_ = 0;
};

}  // namespace viwid::daemon
