/// \file
/// World's FCL reference path (the *_fcl queries; see world_impl.hpp for why
/// it is an object file of its own): built or brought up to date lazily, under
/// its lock, by the first *_fcl query after add() / remove().
#include <sbmpc/collision/world.hpp>

#include "world_impl.hpp"

namespace sbmpc::collision {

using detail::V3;

const detail::FclReference& World::Impl::ensure_fcl() const {
  if (fcl_dirty.load(std::memory_order_acquire)) [[unlikely]] {
    const std::lock_guard<std::mutex> lock(fcl_mutex);
    if (fcl_dirty.load(std::memory_order_relaxed)) {
      if (!fcl) fcl = {new detail::FclReference(dim, r), [](detail::FclReference* p) { delete p; }};
      for (std::size_t id = 0; id < entries.size(); ++id) {
        const detail::Entry& e = entries[id];
        if (!e.alive && fcl->has(id)) fcl->remove(id);  // removed since the last *_fcl query
        if (e.alive && !fcl->has(id))
          fcl_built.fetch_add(fcl->add(id, e.shape, e.ring, e.terrain_base, e.terrain_top),
                              std::memory_order_relaxed);
      }
      fcl->setup();
      fcl_dirty.store(false, std::memory_order_release);
    }
  }
  return *fcl;
}

bool World::Impl::fcl_free(const V3& a, const V3& b) const { return ensure_fcl().free(a, b); }

bool World::point_free_fcl(const Eigen::Vector2d& p) const {
  const V3 q(p.x(), p.y(), 0.0);
  return impl_->fcl_free(q, q);
}

bool World::point_free_fcl(const Eigen::Vector3d& p) const {
  const V3 q = impl_->to_world(p);
  return impl_->fcl_free(q, q);
}

bool World::segment_free_fcl(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  return impl_->fcl_free(V3(a.x(), a.y(), 0.0), V3(b.x(), b.y(), 0.0));
}

bool World::segment_free_fcl(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return impl_->fcl_free(impl_->to_world(a), impl_->to_world(b));
}

}  // namespace sbmpc::collision
