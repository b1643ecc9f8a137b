#pragma once
/// \file
/// The search graph's edge pool: a growable array of trivially copyable
/// elements that grows without a second copy. std::vector grows by allocating a
/// second buffer and copying into it, so a large graph briefly holds its old
/// and its new buffer (the peak memory of a big search is set by its last
/// doubling). A small pool grows with std::realloc; a large one is a mapping on
/// huge pages whose pages move to the grown range (huge_pages::grow(), mremap).
/// Indexing is a vector's.
#include <sbmpc/core/huge_pages.hpp>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

namespace sbmpc {

template <class T>
class Pool {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "Pool moves its elements with realloc");
  static_assert(alignof(T) <= alignof(std::max_align_t));

 public:
  Pool() = default;
  Pool(const Pool& o) { *this = o; }
  Pool(Pool&& o) noexcept { swap(o); }
  Pool& operator=(const Pool& o) {
    if (this != &o) {
      size_ = 0;
      reserve(o.size_);
      if (o.size_ > 0) std::memcpy(static_cast<void*>(data_), o.data_, o.size_ * sizeof(T));
      size_ = o.size_;
    }
    return *this;
  }
  Pool& operator=(Pool&& o) noexcept {
    swap(o);
    return *this;
  }
  ~Pool() { huge_pages::release(data_, capacity_ * sizeof(T)); }

  [[nodiscard]] T& operator[](std::size_t i) { return data_[i]; }
  [[nodiscard]] const T& operator[](std::size_t i) const { return data_[i]; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] T& back() { return data_[size_ - 1]; }

  /// Keeps the capacity (a warm search allocates nothing).
  void clear() { size_ = 0; }
  void reserve(std::size_t n) {
    if (n > capacity_) regrow(n);
  }
  void push_back(const T& v) {
    if (size_ == capacity_) regrow(capacity_ == 0 ? 16 : 2 * capacity_);
    data_[size_++] = v;
  }
  /// A value-initialised element at the end.
  T& emplace_back() {
    push_back(T{});
    return back();
  }
  void swap(Pool& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

 private:
  void regrow(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    // data_ is still valid when this throws
    data_ = static_cast<T*>(huge_pages::grow(data_, capacity_ * sizeof(T), n * sizeof(T), size_ * sizeof(T)));
    capacity_ = n;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace sbmpc
