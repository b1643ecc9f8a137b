/// \file
/// FCL shapes, the DynamicAABBTree manager and the reference queries (see
/// fcl_reference.hpp).
#include "fcl_reference.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "heightmap.hpp"
#include "polygon.hpp"

namespace sbmpc::collision::detail {

namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using FclObject = fcl::CollisionObjectd;

/// Half height of the FCL prisms that stand for a 2D world's infinite ones.
constexpr double tall_half = 100.0;

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

std::unique_ptr<FclObject> make_fcl_object(std::shared_ptr<fcl::CollisionGeometryd> geom, const Eigen::Matrix3d& rot,
                                           const V3& pos) {
  geom->computeLocalAABB();
  auto obj = std::make_unique<FclObject>(std::move(geom));
  obj->setTransform(rot, pos);
  obj->computeAABB();
  return obj;
}

/// Convex triangular prism (a, b, c counter-clockwise) over [z0, z1].
std::shared_ptr<fcl::Convexd> make_prism(const V2& a, const V2& b, const V2& c, double z0, double z1) {
  auto verts = std::make_shared<std::vector<V3>>(std::vector<V3>{V3(a.x(), a.y(), z0), V3(b.x(), b.y(), z0),
                                                                 V3(c.x(), c.y(), z0), V3(a.x(), a.y(), z1),
                                                                 V3(b.x(), b.y(), z1), V3(c.x(), c.y(), z1)});
  // Faces counter-clockwise seen from outside: top, bottom, three sides.
  auto faces = std::make_shared<std::vector<int>>(std::vector<int>{
      3, 3, 4, 5,     // top (+z)
      3, 0, 2, 1,     // bottom (-z)
      4, 0, 1, 4, 3,  // side a-b
      4, 1, 2, 5, 4,  // side b-c
      4, 2, 0, 3, 5,  // side c-a
  });
  return std::make_shared<fcl::Convexd>(verts, 5, faces);
}

/// A heightmap's boundary mesh (heightmap.hpp) as an FCL BVH (OBBRSS).
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> make_terrain_bvh(const Heightmap& t, double base) {
  const TerrainMesh m = terrain_mesh(t, base);
  std::vector<fcl::Triangle> tris;
  tris.reserve(m.triangles.size());
  for (const auto& f : m.triangles) tris.emplace_back(f[0], f[1], f[2]);
  auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  mesh->beginModel(static_cast<int>(tris.size()), static_cast<int>(m.points.size()));
  mesh->addSubModel(m.points, tris);
  mesh->endModel();
  return mesh;
}

/// Per-thread FCL query objects, reused by every query of that thread.
struct FclScratch {
  std::shared_ptr<fcl::Sphered> sphere = std::make_shared<fcl::Sphered>(1.0);
  std::shared_ptr<fcl::Capsuled> capsule = std::make_shared<fcl::Capsuled>(1.0, 1.0);
  std::shared_ptr<fcl::Capsuled> probe = std::make_shared<fcl::Capsuled>(1.0, 1.0);
  FclObject sphere_obj{sphere};
  FclObject capsule_obj{capsule};
  FclObject probe_obj{probe};
  fcl::CollisionRequestd request{};
  fcl::CollisionResultd result{};
  bool hit = false;
};

FclScratch& fcl_scratch() {
  thread_local FclScratch scratch;
  return scratch;
}

bool fcl_stop_at_first_contact(FclObject* o1, FclObject* o2, void* data) {
  auto& s = *static_cast<FclScratch*>(data);
  s.result.clear();
  fcl::collide(o1, o2, s.request, s.result);
  if (s.result.isCollision()) s.hit = true;
  return s.hit;  // true stops the broad-phase traversal
}

}  // namespace

struct FclReference::Impl {
  /// The FCL objects of one obstacle id, and a heightmap's probe box.
  struct Record {
    std::vector<std::unique_ptr<FclObject>> objects;
    bool present = false;
    bool terrain = false;
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0, base = 0.0, top = 0.0;
  };

  int dim = 3;
  double r = 0.0;
  std::vector<Record> records;  ///< indexed by obstacle id
  mutable fcl::DynamicAABBTreeCollisionManagerd manager;
};

FclReference::FclReference(int dimension, double vehicle_radius) : impl_(std::make_unique<Impl>()) {
  impl_->dim = dimension;
  impl_->r = vehicle_radius;
}

FclReference::~FclReference() = default;

std::size_t FclReference::add(std::size_t id, const Obstacle& shape, const std::vector<V2>& ring, double terrain_base,
                              double terrain_top) {
  Impl& m = *impl_;
  const int dim = m.dim;
  Impl::Record rec;
  const Eigen::Matrix3d rot_id = Eigen::Matrix3d::Identity();
  std::visit(overloaded{
                 [&](const Sphere& s) {
                   if (dim == 3)
                     rec.objects.push_back(make_fcl_object(std::make_shared<fcl::Sphered>(s.radius), rot_id, s.center));
                   else
                     rec.objects.push_back(make_fcl_object(std::make_shared<fcl::Cylinderd>(s.radius, 2 * tall_half),
                                                           rot_id, V3(s.center.x(), s.center.y(), 0.0)));
                 },
                 [&](const Box& b) {
                   const Eigen::Matrix3d rot = Eigen::AngleAxisd(b.yaw, V3::UnitZ()).toRotationMatrix();
                   const double sz = dim == 3 ? b.size.z() : 2 * tall_half;
                   const V3 c = dim == 3 ? b.center : V3(b.center.x(), b.center.y(), 0.0);
                   rec.objects.push_back(make_fcl_object(std::make_shared<fcl::Boxd>(b.size.x(), b.size.y(), sz), rot, c));
                 },
                 [&](const Polygon& p) {
                   const double z0 = dim == 3 ? p.z_min : -tall_half;
                   const double z1 = dim == 3 ? p.z_max : tall_half;
                   const auto tris = triangulate(ring);
                   if (tris.empty())
                     throw std::runtime_error("sbmpc::collision::World: the FCL reference path could not triangulate "
                                              "polygon obstacle " +
                                              std::to_string(id) + " (degenerate geometry)");
                   for (const auto& t : tris)
                     rec.objects.push_back(
                         make_fcl_object(make_prism(ring[t[0]], ring[t[1]], ring[t[2]], z0, z1), rot_id, V3::Zero()));
                 },
                 [&](const Heightmap& t) {
                   rec.objects.push_back(make_fcl_object(make_terrain_bvh(t, terrain_base), rot_id, V3::Zero()));
                   rec.terrain = true;
                   rec.x0 = t.origin.x();
                   rec.y0 = t.origin.y();
                   rec.x1 = t.origin.x() + static_cast<double>(t.depths[0].size() - 1) * t.cell;
                   rec.y1 = t.origin.y() + static_cast<double>(t.depths.size() - 1) * t.cell;
                   rec.base = terrain_base;
                   rec.top = terrain_top;
                 },
             },
             shape);
  if (m.records.size() <= id) m.records.resize(id + 1);
  rec.present = true;
  for (const auto& obj : rec.objects) m.manager.registerObject(obj.get());
  const std::size_t built = rec.objects.size();
  m.records[id] = std::move(rec);
  return built;
}

bool FclReference::has(std::size_t id) const { return id < impl_->records.size() && impl_->records[id].present; }

void FclReference::remove(std::size_t id) {
  if (!has(id)) return;
  Impl::Record& rec = impl_->records[id];
  for (const auto& obj : rec.objects) impl_->manager.unregisterObject(obj.get());
  rec = Impl::Record{};
}

void FclReference::setup() { impl_->manager.setup(); }

bool FclReference::free(const V3& a, const V3& b) const {
  const Impl& m = *impl_;
  FclScratch& s = fcl_scratch();
  const double rq = std::max(m.r, World::thin_radius);
  const V3 d = b - a;
  const double len = d.norm();
  FclObject* query = nullptr;
  if (len > 0.0) {
    s.capsule->radius = rq;
    s.capsule->lz = len;
    s.capsule->computeLocalAABB();
    const Eigen::Matrix3d rot = Eigen::Quaterniond::FromTwoVectors(V3::UnitZ(), d / len).toRotationMatrix();
    s.capsule_obj.setTransform(rot, V3(0.5 * (a + b)));
    s.capsule_obj.computeAABB();
    query = &s.capsule_obj;
  } else {
    s.sphere->radius = rq;
    s.sphere->computeLocalAABB();
    s.sphere_obj.setTransform(Eigen::Matrix3d::Identity(), a);
    s.sphere_obj.computeAABB();
    query = &s.sphere_obj;
  }
  s.hit = false;
  m.manager.collide(query, &s, &fcl_stop_at_first_contact);
  if (s.hit) return false;
  // A query touching no mesh triangle may lie wholly inside a terrain solid.
  for (const Impl::Record& t : m.records) {
    if (!t.present || !t.terrain) continue;
    if (!(a.x() >= t.x0 && a.x() <= t.x1 && a.y() >= t.y0 && a.y() <= t.y1 && a.z() >= t.base && a.z() <= t.top))
      continue;
    const double up = t.top + 1.0 - a.z();
    s.probe->radius = World::thin_radius;
    s.probe->lz = up;
    s.probe->computeLocalAABB();
    s.probe_obj.setTransform(Eigen::Matrix3d::Identity(), V3(a.x(), a.y(), a.z() + 0.5 * up));
    s.probe_obj.computeAABB();
    s.result.clear();
    fcl::collide(&s.probe_obj, t.objects.front().get(), s.request, s.result);
    if (s.result.isCollision()) return false;
  }
  return true;
}

}  // namespace sbmpc::collision::detail
