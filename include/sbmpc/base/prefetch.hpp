#pragma once
/// \file
/// A cache hint: start loading the line holding an address. The search uses it
/// to overlap the cache misses of an expansion's targets (Sbmpo::add_out_edges,
/// StateGrid::prefetch). It never changes a result; where the compiler has no
/// such builtin it does nothing.

namespace sbmpc {

inline void prefetch(const void* address) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

}  // namespace sbmpc
