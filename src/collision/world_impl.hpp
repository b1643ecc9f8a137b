#pragma once
/// \file
/// World's state (pimpl): the obstacle registry, the fast path's compiled
/// scene (rebuilt lazily) and the FCL reference path's state. world.cpp holds
/// the registry and the fast path; world_fcl.cpp the reference path, its own
/// object file, so that programs which never call a *_fcl query link no FCL
/// code (and, linked with --as-needed, do not load libfcl). Private to src/collision.
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <sbmpc/collision/world.hpp>
#include <string>
#include <stdexcept>
#include <vector>

#include "entry.hpp"
#include "fcl_reference.hpp"
#include "scene.hpp"

namespace sbmpc::collision {

struct World::Impl {
  int dim = 3;
  double r = 0.0;
  std::vector<detail::Entry> entries;
  std::size_t live = 0;

  // Fast path: rebuilt by the first query after a change.
  mutable std::mutex rebuild_mutex;
  mutable std::atomic<bool> dirty{true};
  mutable detail::Scene<2> scene2;
  mutable detail::Scene<3> scene3;

  // Reference path (world_fcl.cpp): created / brought up to date by the first *_fcl query
  // after a change, also dropping removed obstacles' FCL objects. Its deleter comes with it,
  // so that a program which never calls a *_fcl query links no FCL code.
  mutable std::mutex fcl_mutex;
  mutable std::atomic<bool> fcl_dirty{true};
  mutable std::unique_ptr<detail::FclReference, void (*)(detail::FclReference*)> fcl{nullptr, nullptr};
  mutable std::atomic<std::size_t> fcl_built{0};

  void ensure_built() const {
    if (dirty.load(std::memory_order_acquire)) [[unlikely]] {
      const std::lock_guard<std::mutex> lock(rebuild_mutex);
      if (!dirty.load(std::memory_order_relaxed)) return;
      if (dim == 2)
        scene2.build(entries, r);
      else
        scene3.build(entries, r);
      dirty.store(false, std::memory_order_release);
    }
  }

  /// The FCL reference path, up to date with the registry (world_fcl.cpp).
  const detail::FclReference& ensure_fcl() const;

  std::size_t add_entry(detail::Entry&& e) {
    e.alive = true;
    entries.push_back(std::move(e));
    ++live;
    dirty.store(true, std::memory_order_release);
    fcl_dirty.store(true, std::memory_order_release);
    return entries.size() - 1;
  }

  [[nodiscard]] const detail::Entry& entry(std::size_t id) const {
    if (id >= entries.size() || !entries[id].alive)
      throw std::out_of_range("sbmpc::collision::World: no obstacle with id " + std::to_string(id));
    return entries[id];
  }

  [[nodiscard]] detail::V3 to_world(const detail::V3& p) const { return dim == 2 ? detail::V3(p.x(), p.y(), 0.0) : p; }

  [[nodiscard]] bool fcl_free(const detail::V3& a, const detail::V3& b) const;  // world_fcl.cpp
};

}  // namespace sbmpc::collision
