#pragma once
/// \file
/// Binary min-heap of node indices with O(log n) decrease-key, increase-key
/// and removal: the PRIORITY queue of Algorithm 2. Each item's heap slot is
/// stored beside it, so no search is needed to find an item.
#include <cassert>
#include <cstdint>
#include <limits>
#include <vector>

namespace sbmpc {

/// The two-component priority of eq. 3.7, ordered lexicographically.
struct Key {
  double k1 = std::numeric_limits<double>::infinity();
  double k2 = std::numeric_limits<double>::infinity();
  friend constexpr bool operator<(const Key& a, const Key& b) {
    return a.k1 < b.k1 || (a.k1 == b.k1 && a.k2 < b.k2);
  }
  friend constexpr bool operator==(const Key& a, const Key& b) { return a.k1 == b.k1 && a.k2 == b.k2; }
};

class IndexedHeap {
 public:
  static constexpr std::uint32_t npos = std::numeric_limits<std::uint32_t>::max();

  /// Reserve room for items 0..n-1 (no allocation afterwards up to n).
  void reserve(std::size_t n) {
    heap_.reserve(n);
    if (slot_.size() < n) slot_.resize(n, npos);
  }
  /// Empty the heap; keeps capacity.
  void clear() {
    for (const auto& e : heap_) slot_[e.item] = npos;
    heap_.clear();
  }
  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] std::size_t size() const { return heap_.size(); }
  /// Bytes held (by capacity).
  [[nodiscard]] std::size_t memory_bytes() const {
    return heap_.capacity() * sizeof(Entry) + slot_.capacity() * sizeof(std::uint32_t);
  }
  [[nodiscard]] bool contains(std::uint32_t item) const { return item < slot_.size() && slot_[item] != npos; }
  [[nodiscard]] Key top_key() const { return heap_.empty() ? Key{} : heap_.front().key; }
  [[nodiscard]] std::uint32_t top() const { return heap_.front().item; }
  [[nodiscard]] Key key_of(std::uint32_t item) const { return heap_[slot_[item]].key; }

  /// Insert `item`, or change its key when it is already queued.
  void push_or_update(std::uint32_t item, Key key) {
    if (item >= slot_.size()) slot_.resize(std::max<std::size_t>(item + 1, 2 * slot_.size()), npos);
    if (slot_[item] == npos) {
      heap_.push_back({key, item});
      slot_[item] = static_cast<std::uint32_t>(heap_.size() - 1);
      sift_up(slot_[item]);
      return;
    }
    const std::uint32_t s = slot_[item];
    const Key old = heap_[s].key;
    heap_[s].key = key;
    if (key < old) sift_up(s);
    else sift_down(s);
  }

  /// Remove `item` if queued.
  void remove(std::uint32_t item) {
    if (!contains(item)) return;
    const std::uint32_t s = slot_[item];
    slot_[item] = npos;
    const std::uint32_t last = static_cast<std::uint32_t>(heap_.size() - 1);
    if (s != last) {
      const std::uint32_t moved = heap_[last].item;
      place(s, heap_[last]);
      heap_.pop_back();
      sift_up(s);
      sift_down(slot_[moved]);
    } else {
      heap_.pop_back();
    }
  }

  /// Remove and return the top item.
  std::uint32_t pop() {
    const std::uint32_t item = top();
    remove(item);
    return item;
  }

 private:
  struct Entry {
    Key key;
    std::uint32_t item;
  };

  void place(std::uint32_t s, const Entry& e) {
    heap_[s] = e;
    slot_[e.item] = s;
  }
  void sift_up(std::uint32_t s) {
    const Entry e = heap_[s];
    while (s > 0) {
      const std::uint32_t parent = (s - 1) / 2;
      if (!(e.key < heap_[parent].key)) break;
      place(s, heap_[parent]);
      s = parent;
    }
    place(s, e);
  }
  void sift_down(std::uint32_t s) {
    const std::size_t n = heap_.size();
    if (s >= n) return;
    const Entry e = heap_[s];
    for (;;) {
      std::size_t child = 2 * static_cast<std::size_t>(s) + 1;
      if (child >= n) break;
      if (child + 1 < n && heap_[child + 1].key < heap_[child].key) ++child;
      if (!(heap_[child].key < e.key)) break;
      place(s, heap_[child]);
      s = static_cast<std::uint32_t>(child);
    }
    place(s, e);
  }

  std::vector<Entry> heap_;
  std::vector<std::uint32_t> slot_;
};

}  // namespace sbmpc
