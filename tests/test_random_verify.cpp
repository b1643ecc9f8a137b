// Randomized verification at scale (issue 11): random problems over all four
// models and every obstacle type (spheres, yawed boxes, polygons, heightmap
// terrain), random bounds, starts, goals, vehicle radius and integrator. Every
// successful plan is replayed with an Euler / RK4 loop written here (not
// sbmpc::simulate) and judged by a brute-force checker written here (none of
// sbmpc::collision's code): every state inside the state bounds (and the
// model's guard), every input inside the input bounds, the segment between
// each two consecutive integration states sampled every 5 mm against every
// obstacle with exact point distances (so a violation deeper than 5 mm is
// caught), the last position in the goal. Failures print the seed.
//
// Count: SBMPC_RANDOM_PROBLEMS (default SBMPC_RANDOM_DEFAULT_COUNT: 800 problems
// in an optimized build, 100 under sanitizers; tests/CMakeLists.txt), first seed
// SBMPC_RANDOM_SEED (default 1). Long mode: SBMPC_RANDOM_PROBLEMS=10000.
#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/core.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/models/models.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <variant>
#include <vector>

namespace {

namespace col = sbmpc::collision;
namespace models = sbmpc::models;
using sbmpc::Vec;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

// ---------------------------------------------------------------------------
// Independent geometry (points only; segments are sampled densely)
// ---------------------------------------------------------------------------

double point_segment_distance(const V3& p, const V3& a, const V3& b) {
  const V3 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

/// Crossing-number point-in-polygon with a ray towards -y (the library casts towards +x).
bool inside_polygon(const std::vector<V2>& v, const V2& p) {
  bool in = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    const V2& a = v[i];
    const V2& b = v[j];
    if ((a.x() <= p.x()) != (b.x() <= p.x())) {
      const double y = a.y() + (p.x() - a.x()) * (b.y() - a.y()) / (b.x() - a.x());
      if (y < p.y()) in = !in;
    }
  }
  return in;
}

double polygon_xy_distance(const std::vector<V2>& v, const V2& p) {
  if (inside_polygon(v, p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    best = std::min(best, point_segment_distance(V3(p.x(), p.y(), 0), V3(v[j].x(), v[j].y(), 0),
                                                 V3(v[i].x(), v[i].y(), 0)));
  return best;
}

/// Distance from p to the triangle (a, b, c): the plane distance when p
/// projects inside, else the nearest edge.
double point_triangle_distance(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  if (nn > 0.0) {
    const V3 q = p - n * ((p - a).dot(n) / nn);  // projection onto the plane
    const double s1 = (b - a).cross(q - a).dot(n), s2 = (c - b).cross(q - b).dot(n), s3 = (a - c).cross(q - c).dot(n);
    if (s1 >= 0 && s2 >= 0 && s3 >= 0) return (p - q).norm();
  }
  return std::min({point_segment_distance(p, a, b), point_segment_distance(p, b, c), point_segment_distance(p, c, a)});
}

struct Terrain {
  V2 origin;
  double cell;
  std::vector<std::vector<double>> depths;  // rows along y, entries along x
  double base;
  [[nodiscard]] V3 at(std::size_t i, std::size_t j, bool bottom = false) const {
    return {origin.x() + static_cast<double>(j) * cell, origin.y() + static_cast<double>(i) * cell,
            bottom ? base : depths[i][j]};
  }
  /// Surface height by the format's definition (two triangles per cell, diagonal (i, j)-(i+1, j+1)).
  [[nodiscard]] std::optional<double> height(double x, double y) const {
    const double gx = (x - origin.x()) / cell, gy = (y - origin.y()) / cell;
    const double cols = static_cast<double>(depths[0].size()), rows = static_cast<double>(depths.size());
    if (!(gx >= 0 && gy >= 0 && gx <= cols - 1 && gy <= rows - 1)) return std::nullopt;
    const auto j = static_cast<std::size_t>(std::min(std::floor(gx), cols - 2));
    const auto i = static_cast<std::size_t>(std::min(std::floor(gy), rows - 2));
    const double fx = gx - static_cast<double>(j), fy = gy - static_cast<double>(i);
    const double z00 = depths[i][j], zx = depths[i][j + 1], zy = depths[i + 1][j], zxy = depths[i + 1][j + 1];
    // Plane through the triangle the point lies in.
    return fx >= fy ? z00 + fx * (zx - z00) + fy * (zxy - zx) : z00 + fy * (zy - z00) + fx * (zxy - zy);
  }
  [[nodiscard]] double distance(const V3& p) const {
    if (const auto h = height(p.x(), p.y()); h && p.z() >= base && p.z() <= *h) return 0.0;
    const std::size_t R = depths.size(), C = depths[0].size();
    double best = std::numeric_limits<double>::infinity();
    auto tri = [&](const V3& a, const V3& b, const V3& c) { best = std::min(best, point_triangle_distance(p, a, b, c)); };
    for (std::size_t i = 0; i + 1 < R; ++i)
      for (std::size_t j = 0; j + 1 < C; ++j) {
        tri(at(i, j), at(i, j + 1), at(i + 1, j + 1));
        tri(at(i, j), at(i + 1, j + 1), at(i + 1, j));
      }
    auto skirt = [&](std::size_t i0, std::size_t j0, std::size_t i1, std::size_t j1) {
      tri(at(i0, j0), at(i1, j1), at(i1, j1, true));
      tri(at(i0, j0), at(i1, j1, true), at(i0, j0, true));
    };
    for (std::size_t j = 0; j + 1 < C; ++j) {
      skirt(0, j, 0, j + 1);
      skirt(R - 1, j, R - 1, j + 1);
    }
    for (std::size_t i = 0; i + 1 < R; ++i) {
      skirt(i, 0, i + 1, 0);
      skirt(i, C - 1, i + 1, C - 1);
    }
    tri(at(0, 0, true), at(0, C - 1, true), at(R - 1, C - 1, true));
    tri(at(0, 0, true), at(R - 1, C - 1, true), at(R - 1, 0, true));
    return best;
  }
};

/// One obstacle as the test knows it (and as it is handed to the library).
struct Obs {
  enum Kind { sphere, box, polygon, terrain } kind;
  V3 c = V3::Zero();
  double radius = 0;
  V3 size = V3::Zero();
  double yaw = 0;
  std::vector<V2> verts;
  double z0 = 0, z1 = 0;
  Terrain ter;
  V3 lo, hi;  // bounding box (not inflated)
};

/// The brute-force judge: exact point distances, dense sampling of segments.
struct Judge {
  int dim;  // 2 or 3
  double r;
  std::vector<Obs> obs;
  static constexpr double step = 0.005;  // sample spacing along a segment [m]

  [[nodiscard]] double distance(const Obs& o, V3 p) const {
    if (dim == 2) p.z() = 0.0;
    switch (o.kind) {
      case Obs::sphere: {
        V3 d = p - o.c;
        if (dim == 2) d.z() = 0.0;
        return std::max(0.0, d.norm() - o.radius);
      }
      case Obs::box: {
        const double cs = std::cos(o.yaw), sn = std::sin(o.yaw);
        const V3 d = p - o.c;
        const V3 q(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), dim == 2 ? 0.0 : d.z());
        const V3 h = 0.5 * o.size;
        V3 out = V3::Zero();
        for (int k = 0; k < dim; ++k) out[k] = std::max(0.0, std::abs(q[k]) - h[k]);
        return out.norm();
      }
      case Obs::polygon: {
        const double dxy = polygon_xy_distance(o.verts, p.head<2>());
        if (dim == 2) return dxy;
        const double dz = std::max({o.z0 - p.z(), p.z() - o.z1, 0.0});
        return std::sqrt(dxy * dxy + dz * dz);
      }
      case Obs::terrain:
        return o.ter.distance(p);
    }
    return 0.0;
  }
  [[nodiscard]] bool near_box(const Obs& o, const V3& a, const V3& b) const {
    for (int k = 0; k < dim; ++k)
      if (std::max(a[k], b[k]) < o.lo[k] - r - 0.01 || std::min(a[k], b[k]) > o.hi[k] + r + 0.01) return false;
    return true;
  }
  /// A sample of a -> b closer than r - step to some obstacle (or inside one):
  /// a true collision of the vehicle sphere swept along a -> b.
  [[nodiscard]] std::optional<std::string> segment_violation(const V3& a, const V3& b) const {
    const double len = (b - a).norm();
    const int n = std::max(2, static_cast<int>(std::ceil(len / step)) + 1);
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const Obs& o = obs[k];
      if (!near_box(o, a, b)) continue;
      for (int i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / (n - 1);
        const double d = distance(o, a + t * (b - a));
        if (d == 0.0 || d < r - step)
          return "obstacle " + std::to_string(k) + " (kind " + std::to_string(o.kind) + ") at distance " +
                 std::to_string(d) + " < vehicle radius " + std::to_string(r);
      }
    }
    return std::nullopt;
  }
};

// ---------------------------------------------------------------------------
// Independent replay
// ---------------------------------------------------------------------------

template <class M>
Vec<M::state_dim> step(const M& m, sbmpc::Integrator method, const Vec<M::state_dim>& x, const Vec<M::input_dim>& u,
                       double dt) {
  if (method == sbmpc::Integrator::euler) return x + dt * m.derivative(x, u);
  const auto k1 = m.derivative(x, u);
  const auto k2 = m.derivative(Vec<M::state_dim>(x + 0.5 * dt * k1), u);
  const auto k3 = m.derivative(Vec<M::state_dim>(x + 0.5 * dt * k2), u);
  const auto k4 = m.derivative(Vec<M::state_dim>(x + dt * k3), u);
  return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// ---------------------------------------------------------------------------
// The generator
// ---------------------------------------------------------------------------

struct Rng {
  std::mt19937_64 g;
  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); }
  int i(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g); }
};

template <class M>
V3 position3(const M& m, const Vec<M::state_dim>& x) {
  const auto p = m.position(x);
  return M::position_dim == 3 ? V3(p[0], p[1], p[M::position_dim - 1]) : V3(p[0], p[1], 0.0);
}

struct Tally {
  std::size_t problems = 0, planned = 0, success = 0, no_path = 0, limit = 0, skipped = 0;
  std::size_t failures = 0;
  std::size_t by_kind[4] = {0, 0, 0, 0};  // obstacles of successful plans, per kind
  std::vector<std::string> failed;
  std::map<std::string, std::size_t> skips;  ///< why the library rejected generated scenarios (digits dropped)
};

/// Generate problem `seed` for model M, plan it, judge a success. Returns a
/// failure description (empty when the problem passed).
template <class M>
std::string run_one(std::uint64_t seed, Tally& tally) {
  constexpr int S = M::state_dim, P = M::position_dim;
  constexpr bool nps = S == 12;
  Rng rng{std::mt19937_64(seed)};
  M model;
  sbmpc::Problem<M> pr = sbmpc::default_problem(model, Vec<S>::Zero(), {});
  // Position bounds: a random box; the rest the model's defaults.
  const int pos0 = nps ? 6 : 0;
  const double extent = nps ? rng.u(40, 70) : rng.u(15, 35);
  for (int k = 0; k < P; ++k) {
    const double lo = rng.u(-20, 10);
    const double w = k == 2 ? rng.u(10, 20) : extent;
    pr.state_bounds.min[pos0 + k] = lo;
    pr.state_bounds.max[pos0 + k] = lo + w;
  }
  auto in_box = [&](const V3& p, double margin) {
    for (int k = 0; k < P; ++k)
      if (p[k] < pr.state_bounds.min[pos0 + k] + margin || p[k] > pr.state_bounds.max[pos0 + k] - margin) return false;
    return true;
  };
  auto random_point = [&](double margin) {
    V3 p = V3::Zero();
    for (int k = 0; k < P; ++k) p[k] = rng.u(pr.state_bounds.min[pos0 + k] + margin, pr.state_bounds.max[pos0 + k] - margin);
    return p;
  };
  V3 start = random_point(2.0), goal;
  for (int tries = 0;; ++tries) {
    const double dist = nps ? rng.u(12, 35) : rng.u(4, 15);
    const double az = rng.u(-pi, pi), el = P == 3 ? rng.u(-0.2, 0.2) : 0.0;
    goal = start + dist * V3(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el));
    if (in_box(goal, 1.0)) break;
    if (tries > 50) {
      start = random_point(2.0);
      tries = 0;
    }
  }
  const double heading = std::atan2(goal.y() - start.y(), goal.x() - start.x()) + rng.u(-1.0, 1.0);
  Vec<S> x0 = Vec<S>::Zero();
  for (int k = 0; k < P; ++k) x0[pos0 + k] = start[k];
  x0[S - 1] = heading;  // psi is the last state of every shipped model
  if constexpr (nps) x0[0] = rng.u(0.0, 1.5);  // surge speed
  pr.start = x0;
  pr.goal.radius = nps ? rng.u(1.5, 3.0) : rng.u(0.4, 1.2);
  for (int k = 0; k < P; ++k) pr.goal.position[k] = goal[k];

  Judge judge{P, rng.u(0.0, 1.0) < 0.3 ? 0.0 : rng.u(0.01, 0.4), {}};
  std::vector<col::Obstacle> obstacles;
  const int n_obs = rng.i(0, 8);
  for (int k = 0; k < n_obs; ++k) {
    Obs o;
    o.kind = static_cast<Obs::Kind>(rng.i(0, P == 3 ? 3 : 2));
    const V3 along = start + rng.u(0.1, 0.9) * (goal - start);
    V3 c = along + V3(rng.u(-4, 4), rng.u(-4, 4), P == 3 ? rng.u(-2, 2) : 0.0);
    col::Obstacle lib;
    switch (o.kind) {
      case Obs::sphere: {
        o.c = c;
        o.radius = rng.u(0.3, 2.5);
        o.lo = c.array() - o.radius;
        o.hi = c.array() + o.radius;
        lib = col::Sphere{c, o.radius};
        break;
      }
      case Obs::box: {
        o.c = c;
        o.size = V3(rng.u(0.3, 4), rng.u(0.3, 4), P == 3 ? rng.u(0.5, 6) : 0.0);
        o.yaw = rng.u(-pi, pi);
        const double ex = std::abs(std::cos(o.yaw)) * o.size.x() / 2 + std::abs(std::sin(o.yaw)) * o.size.y() / 2;
        const double ey = std::abs(std::sin(o.yaw)) * o.size.x() / 2 + std::abs(std::cos(o.yaw)) * o.size.y() / 2;
        o.lo = c - V3(ex, ey, o.size.z() / 2);
        o.hi = c + V3(ex, ey, o.size.z() / 2);
        lib = col::Box{c, o.size, o.yaw};
        break;
      }
      case Obs::polygon: {
        // Star-shaped about c: sorted distinct angles, so the ring is simple.
        const int nv = rng.i(3, 10);
        std::vector<double> ang;
        for (int v = 0; v < nv; ++v) ang.push_back(rng.u(0, 2 * pi));
        std::sort(ang.begin(), ang.end());
        // Star-shaped about c only when every angular gap (the closing one too)
        // is below pi; a larger gap lets an edge pass behind c and cross others.
        bool ok = true;
        for (int v = 0; v < nv; ++v) {
          const double gap = v + 1 < nv ? ang[v + 1] - ang[v] : ang[0] + 2 * pi - ang[v];
          ok = ok && gap > 0.05 && gap < pi - 0.05;
        }
        if (!ok) continue;
        col::Polygon pg;
        o.lo = V3::Constant(1e300);
        o.hi = V3::Constant(-1e300);
        for (const double a : ang) {
          const double rr = rng.u(0.5, 3.0);
          const V2 q(c.x() + rr * std::cos(a), c.y() + rr * std::sin(a));
          o.verts.push_back(q);
          pg.vertices.push_back(q);
          o.lo.head<2>() = o.lo.head<2>().cwiseMin(q);
          o.hi.head<2>() = o.hi.head<2>().cwiseMax(q);
        }
        o.z0 = c.z() - rng.u(0.5, 4);
        o.z1 = c.z() + rng.u(0.5, 4);
        o.lo.z() = o.z0;
        o.hi.z() = o.z1;
        pg.z_min = o.z0;
        pg.z_max = o.z1;
        lib = pg;
        break;
      }
      case Obs::terrain: {
        const int rows = rng.i(2, 6), cols = rng.i(2, 6);
        o.ter.cell = rng.u(1.0, 4.0);
        o.ter.origin = V2(c.x() - rng.u(0, cols * o.ter.cell), c.y() - rng.u(0, rows * o.ter.cell));
        const double zlo = pr.state_bounds.min[pos0 + 2], zhi = pr.state_bounds.max[pos0 + 2];
        o.ter.depths.assign(static_cast<std::size_t>(rows), std::vector<double>(static_cast<std::size_t>(cols)));
        double zmin = 1e300, zmax = -1e300;
        for (auto& row : o.ter.depths)
          for (double& z : row) {
            z = zlo + rng.u(0.0, 0.6) * (zhi - zlo);
            zmin = std::min(zmin, z);
            zmax = std::max(zmax, z);
          }
        o.ter.base = std::min(zmin, zlo) - 1.0;
        o.lo = V3(o.ter.origin.x(), o.ter.origin.y(), o.ter.base);
        o.hi = V3(o.ter.origin.x() + (cols - 1) * o.ter.cell, o.ter.origin.y() + (rows - 1) * o.ter.cell, zmax);
        col::Heightmap h;
        h.origin = o.ter.origin;
        h.cell = o.ter.cell;
        h.depths = o.ter.depths;
        h.base = o.ter.base;
        lib = h;
        break;
      }
    }
    // Keep the start and the goal's centre clear (the judge decides).
    Judge one{P, judge.r, {o}};
    if (one.distance(o, start) <= judge.r + 0.2 || one.distance(o, goal) <= judge.r + pr.goal.radius) continue;
    judge.obs.push_back(o);
    obstacles.push_back(lib);
  }

  sbmpc::io::TypedScenario<M> ts;
  ts.model = model;
  ts.problem = pr;
  ts.info.name = "random/" + std::to_string(seed);
  ts.info.vehicle_radius = judge.r;
  ts.info.obstacles = obstacles;
  ts.settings = sbmpc::default_settings(model);
  ts.settings.integrator = rng.u(0, 1) < 0.5 ? sbmpc::Integrator::euler : sbmpc::Integrator::rk4;
  ts.settings.max_expansions = nps ? 300 : (P == 3 ? 1500 : 3000);
  ts.settings.time_limit = 0.0;  // deterministic: budgets in expansions
  ++tally.problems;
  std::optional<sbmpc::io::Scenario> sc;
  try {
    sc.emplace(sbmpc::io::make_scenario(std::move(ts)));
  } catch (const sbmpc::io::ScenarioError& e) {
    // The library's rules are stricter than the generator's own clearance test
    // (e.g. the start within the vehicle radius of an obstacle's corner).
    ++tally.skipped;
    std::string why = e.what();
    why.erase(std::remove_if(why.begin(), why.end(), [](char ch) { return ch >= '0' && ch <= '9'; }), why.end());
    ++tally.skips[why];
    return {};
  }
  const auto& t = sc->template as<M>();
  sbmpc::Sbmpo<M, col::World> planner(t.model, *t.world, t.settings);
  const auto plan = planner.plan(t.problem);
  ++tally.planned;
  if (plan.status == sbmpc::PlanStatus::no_path) ++tally.no_path;
  if (plan.status == sbmpc::PlanStatus::limit_reached) ++tally.limit;
  if (plan.status != sbmpc::PlanStatus::success) return {};
  ++tally.success;
  for (const Obs& o : judge.obs) ++tally.by_kind[o.kind];

  // Replay independently and judge.
  const double dt = t.settings.integration_step;
  Vec<S> x = t.problem.start;
  if (!t.problem.state_bounds.contains(x)) return "start outside the bounds";
  V3 p = position3(model, x);
  double elapsed = 0.0;
  std::size_t k = 0;
  for (const auto& c : plan.controls) {
    if (!t.problem.input_bounds.contains(c.input)) return "control " + std::to_string(k) + " outside the input bounds";
    if (std::abs(c.t - elapsed) > 1e-9 * (1 + elapsed)) return "control " + std::to_string(k) + " not contiguous";
    const long steps = std::lround(c.duration / dt);
    if (steps < 1 || std::abs(static_cast<double>(steps) * dt - c.duration) > 1e-9 * (1 + c.duration))
      return "control " + std::to_string(k) + " duration not a whole number of steps";
    for (long s = 0; s < steps; ++s) {
      const Vec<S> xn = step(model, t.settings.integrator, x, c.input, dt);
      const V3 pn = position3(model, xn);
      elapsed += dt;
      const std::string at = " at t = " + std::to_string(elapsed);
      if (!t.problem.state_bounds.contains(xn)) return "state outside the bounds" + at;
      if constexpr (sbmpc::GuardedModel<M>) {
        if (!model.valid(xn)) return "state fails the model's guard" + at;
      }
      if (const auto v = judge.segment_violation(p, pn)) return "segment" + at + " hits " + *v;
      x = xn;
      p = pn;
    }
    ++k;
  }
  const V3 g = P == 3 ? V3(goal) : V3(goal.x(), goal.y(), 0.0);
  if ((p - g).norm() > t.problem.goal.radius + 1e-9) return "the last position is not in the goal region";
  // The planner's own trajectory agrees with the replay.
  if (plan.trajectory.empty() || (plan.trajectory.back().state - x).norm() > 1e-6 * (1 + x.norm()))
    return "the plan's trajectory differs from the independent replay";
  return {};
}

std::size_t env_count(const char* name, std::size_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return static_cast<std::size_t>(std::strtoull(v, nullptr, 10));
}

}  // namespace

TEST_CASE("random verification: every successful plan of random problems replays and is collision-free",
          "[random][verify]") {
  const std::size_t count = env_count("SBMPC_RANDOM_PROBLEMS", SBMPC_RANDOM_DEFAULT_COUNT);
  const std::size_t first = env_count("SBMPC_RANDOM_SEED", 1);
  Tally tally;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t seed = first; seed < first + count; ++seed) {
    std::string failure;
    const char* model = "";
    switch (seed % 4) {
      case 0: failure = run_one<models::Kinematic2D>(seed, tally), model = "kinematic2d"; break;
      case 1: failure = run_one<models::Kinematic3D>(seed, tally), model = "kinematic3d"; break;
      case 2: failure = run_one<models::NpsAuv2Decoupled>(seed, tally), model = "nps_auv2_decoupled"; break;
      default: failure = run_one<models::NpsAuv2Full>(seed, tally), model = "nps_auv2_full"; break;
    }
    if (!failure.empty()) {
      ++tally.failures;
      tally.failed.push_back("seed " + std::to_string(seed) + " (" + model + "): " + failure);
      std::fprintf(stderr, "random verification FAILED: seed %zu (%s): %s\n", seed, model, failure.c_str());
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr,
               "random verification: %zu problems (seeds %zu..%zu), %zu planned, %zu success, %zu no_path, %zu "
               "limit_reached, %zu skipped by the generator; obstacles in verified plans: %zu spheres, %zu boxes, "
               "%zu polygons, %zu heightmaps; %zu failures; %.1f s\n",
               tally.problems, first, first + count - 1, tally.planned, tally.success, tally.no_path, tally.limit,
               tally.skipped, tally.by_kind[0], tally.by_kind[1], tally.by_kind[2], tally.by_kind[3], tally.failures,
               secs);
  for (const auto& [why, n] : tally.skips) std::fprintf(stderr, "  skipped %zu: %s\n", n, why.c_str());
  CAPTURE(tally.failed);
  CHECK(tally.failures == 0);
  // The suite has teeth only if it verifies plans of every model and obstacle kind.
  CHECK(tally.success >= count / 5);
  for (const std::size_t n : tally.by_kind) CHECK(n > 0);
}
