// Replaces global operator new/delete to count allocations (used by the
// "no allocation per expansion" test). Kept in its own translation unit.
#include <atomic>
#include <cstdlib>
#include <new>

namespace sbmpc_test {
std::atomic<long> allocations{0};
long allocation_count() { return allocations.load(); }
}  // namespace sbmpc_test

void* operator new(std::size_t n) {
  ++sbmpc_test::allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++sbmpc_test::allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
