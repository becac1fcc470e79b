// Storage of the reordering buffer: items sorted by sensor time, ties kept in
// arrival order, bounded in count. The policy (when to release, what is late)
// lives in TimeOrdering; this class only holds and hands out items.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

namespace viwid::daemon {

template <typename T>
class ReorderBuffer {
 public:
  explicit ReorderBuffer(size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  void Insert(int64_t t_ns, T item) { items_.emplace(Key{t_ns, next_seq_++}, std::move(item)); }

  // Moves every item with time <= t_ns to `out`, oldest first.
  void PopUntil(int64_t t_ns, std::vector<std::pair<int64_t, T>>* out) {
    while (!items_.empty() && items_.begin()->first.t_ns <= t_ns) PopFront(out);
  }
  // Moves the oldest items out until at most `capacity` remain (the forced
  // release that keeps memory bounded when time does not advance).
  size_t PopOverflow(std::vector<std::pair<int64_t, T>>* out) {
    size_t n = 0;
    while (items_.size() > capacity_) {
      PopFront(out);
      ++n;
    }
    return n;
  }
  void PopAll(std::vector<std::pair<int64_t, T>>* out) {
    while (!items_.empty()) PopFront(out);
  }
  // Removes the items newer than t_ns; returns how many.
  size_t EraseAfter(int64_t t_ns) {
    size_t n = 0;
    while (!items_.empty() && std::prev(items_.end())->first.t_ns > t_ns) {
      items_.erase(std::prev(items_.end()));
      ++n;
    }
    return n;
  }
  void Clear() { items_.clear(); }

  size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  size_t capacity() const { return capacity_; }

 private:
  struct Key {
    int64_t t_ns;
    uint64_t seq;
    bool operator<(const Key& o) const { return t_ns != o.t_ns ? t_ns < o.t_ns : seq < o.seq; }
  };
  void PopFront(std::vector<std::pair<int64_t, T>>* out) {
    auto it = items_.begin();
    out->emplace_back(it->first.t_ns, std::move(it->second));
    items_.erase(it);
  }

  const size_t capacity_;
  uint64_t next_seq_ = 0;
  std::map<Key, T> items_;
};

}  // namespace viwid::daemon
