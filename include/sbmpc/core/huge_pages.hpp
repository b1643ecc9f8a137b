#pragma once
/// \file
/// Memory for the search graph's large arrays (nodes, edges, the grid's slots)
/// on transparent huge pages. A large search reads them at random (each edge
/// lands in some node's cell), so with 4 KiB pages nearly every access also
/// misses the TLB, and every 4 KiB of a growing array is one page fault. A block
/// of at least `huge_from` bytes is therefore mapped on its own, aligned to
/// 2 MiB and marked MADV_HUGEPAGE before it is first touched (Linux's default
/// THP mode, "madvise", serves exactly such regions); a block grows by moving its
/// pages to a new aligned range (mremap), without a copy. Smaller blocks, and
/// every block where this is not available (not Linux), come from the C library.
/// Measured (BM_PlanCliffFine, two runs paired with the C library's blocks): the fine
/// cliff 0.92-0.94x the time and 282 against 310 MB at its peak without dormant
/// edges, 0.89-0.91x with them; the terrain 0.96-0.97x and 0.89-0.92x; plans of a
/// few thousand nodes (Table 4.3) stay below huge_from and are unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace sbmpc::huge_pages {

/// Blocks of at least this many bytes get their own huge-page mapping.
inline constexpr std::size_t huge_from = std::size_t{4} << 20;
inline constexpr std::size_t huge_page = std::size_t{2} << 20;

/// The mapped size of a block of `bytes` (a multiple of huge_page).
[[nodiscard]] inline std::size_t mapped_size(std::size_t bytes) noexcept {
  return (bytes + huge_page - 1) / huge_page * huge_page;
}

#if defined(__linux__) && defined(MADV_HUGEPAGE) && defined(MREMAP_FIXED)
inline constexpr bool available = true;

/// `size` bytes (a multiple of huge_page) of address space aligned to huge_page, with
/// protection `prot`; nullptr when the system refuses.
[[nodiscard]] inline void* map_aligned(std::size_t size, int prot) noexcept {
  // memory is committed as malloc's own mappings are; a mere reservation (PROT_NONE) is not
  const int flags = MAP_PRIVATE | MAP_ANONYMOUS | (prot == PROT_NONE ? MAP_NORESERVE : 0);
  void* raw = ::mmap(nullptr, size + huge_page, prot, flags, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto begin = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (begin + huge_page - 1) & ~(std::uintptr_t{huge_page} - 1);
  const std::uintptr_t end = begin + size + huge_page;  // keep [aligned, aligned + size)
  if (aligned > begin) ::munmap(raw, aligned - begin);
  if (end > aligned + size) ::munmap(reinterpret_cast<void*>(aligned + size), end - (aligned + size));
  return reinterpret_cast<void*>(aligned);
}

/// A new block of mapped_size(bytes) bytes on huge pages, zero-filled; nullptr when refused.
[[nodiscard]] inline void* map(std::size_t bytes) noexcept {
  const std::size_t size = mapped_size(bytes);
  void* p = map_aligned(size, PROT_READ | PROT_WRITE);
  if (p != nullptr) ::madvise(p, size, MADV_HUGEPAGE);  // a hint: without it, 4 KiB pages
  return p;
}

inline void unmap(void* p, std::size_t bytes) noexcept { ::munmap(p, mapped_size(bytes)); }

/// Block p (of old_bytes, from map()) grown to new_bytes: its pages moved, not
/// copied, to a new aligned range; nullptr (p unchanged) when refused.
[[nodiscard]] inline void* remap(void* p, std::size_t old_bytes, std::size_t new_bytes) noexcept {
  const std::size_t size = mapped_size(new_bytes);
  void* target = map_aligned(size, PROT_NONE);  // reserves the aligned range
  if (target == nullptr) return nullptr;
  void* q = ::mremap(p, mapped_size(old_bytes), size, MREMAP_MAYMOVE | MREMAP_FIXED, target);
  if (q == MAP_FAILED) {
    ::munmap(target, size);
    return nullptr;
  }
  return q;
}
#else
inline constexpr bool available = false;
[[nodiscard]] inline void* map(std::size_t) noexcept { return nullptr; }
inline void unmap(void*, std::size_t) noexcept {}
[[nodiscard]] inline void* remap(void*, std::size_t, std::size_t) noexcept { return nullptr; }
#endif

/// True when a block of `bytes` from allocate()/grow() is a mapping (else malloc's).
[[nodiscard]] constexpr bool is_mapped(std::size_t bytes) noexcept { return available && bytes >= huge_from; }

/// A block of `bytes` for an array: map() from huge_from bytes on, else std::malloc.
/// \throws std::bad_alloc when refused (as malloc's failure would be: a large malloc
/// block is a mapping too). release() needs the same `bytes`.
[[nodiscard]] inline void* allocate(std::size_t bytes) {
  void* p = is_mapped(bytes) ? map(bytes) : std::malloc(bytes == 0 ? 1 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

inline void release(void* p, std::size_t bytes) noexcept {
  if (p == nullptr) return;
  if (is_mapped(bytes)) unmap(p, bytes);
  else std::free(p);
}

/// Block p of old_bytes (from allocate()/grow(), or nullptr) grown to new_bytes, keeping
/// its first `used` bytes: remapped, reallocated in place or moved by the C library
/// (which may remap too), or copied into a new mapping.
[[nodiscard]] inline void* grow(void* p, std::size_t old_bytes, std::size_t new_bytes, std::size_t used) {
  if (p != nullptr && is_mapped(old_bytes)) {
    if (void* q = remap(p, old_bytes, new_bytes)) return q;
  } else if (!is_mapped(new_bytes)) {
    void* q = std::realloc(p, new_bytes);
    if (q == nullptr) throw std::bad_alloc();  // p is still valid
    return q;
  }
  void* q = map(new_bytes);  // is_mapped(new_bytes) here
  if (q == nullptr) throw std::bad_alloc();  // p (if any) is still valid
  if (used > 0) std::memcpy(q, p, used);
  release(p, old_bytes);
  return q;
}

/// A std::allocator for std::vector whose large buffers come from allocate().
template <class T>
struct Allocator {
  static_assert(alignof(T) <= alignof(std::max_align_t), "malloc's alignment (a mapping's is 2 MiB)");
  using value_type = T;
  Allocator() = default;
  template <class U>
  Allocator(const Allocator<U>&) noexcept {}  // NOLINT: rebinding
  [[nodiscard]] T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(huge_pages::allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { huge_pages::release(p, n * sizeof(T)); }
  template <class U>
  friend bool operator==(const Allocator&, const Allocator<U>&) noexcept {
    return true;
  }
};

/// A std::vector whose buffer is a huge-page mapping once it is large.
template <class T>
using Vector = std::vector<T, Allocator<T>>;

}  // namespace sbmpc::huge_pages
