// collision::World and its obstacles (Sphere, Box, Polygon, Heightmap).
#include <sbmpc/python/bindings.hpp>

#include <sbmpc/collision/world.hpp>

#include <string>
#include <vector>

namespace sbmpc::python {
namespace {

using collision::Box;
using collision::Heightmap;
using collision::Obstacle;
using collision::Polygon;
using collision::Sphere;
using collision::World;

/// A 2- or 3-vector as a 3-vector (z = 0 for 2 numbers).
Eigen::Vector3d point3(const Eigen::VectorXd& v, const std::string& field) {
  if (v.size() == 3) return Eigen::Vector3d(v);
  if (v.size() == 2) return {v[0], v[1], 0.0};
  throw std::invalid_argument(field + ": expected 2 or 3 numbers, got " + std::to_string(v.size()));
}

std::string vec_text(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]) + ")";
}

template <class Fn>
auto on_position(const Eigen::VectorXd& p, const std::string& field, Fn&& f) {
  if (p.size() == 2) return f(Eigen::Vector2d(p));
  if (p.size() == 3) return f(Eigen::Vector3d(p));
  throw std::invalid_argument(field + ": expected 2 or 3 numbers, got " + std::to_string(p.size()));
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<Sphere>(m, "Sphere", "A sphere (a circle in a 2-D world; z ignored).")
      .def(py::init([](const Eigen::VectorXd& center, double radius) { return Sphere{point3(center, "center"), radius}; }),
           py::arg("center"), py::arg("radius"), "center: 2 or 3 numbers (z = 0 when 2); radius [m].")
      .def_readwrite("center", &Sphere::center, "Centre (3 numbers).")
      .def_readwrite("radius", &Sphere::radius, "Radius [m].")
      .def("__repr__", [](const Sphere& s) { return "Sphere(center=" + vec_text(s.center) + ", radius=" + std::to_string(s.radius) + ")"; });

  py::class_<Box>(m, "Box", "A box of full edge lengths `size`, rotated by `yaw` [rad] about z (a rectangle in 2-D).")
      .def(py::init([](const Eigen::VectorXd& center, const Eigen::VectorXd& size, double yaw) {
             return Box{point3(center, "center"), point3(size, "size"), yaw};
           }),
           py::arg("center"), py::arg("size"), py::arg("yaw") = 0.0,
           "center, size: 2 or 3 numbers (z = 0 when 2); yaw [rad].")
      .def_readwrite("center", &Box::center, "Centre (3 numbers).")
      .def_readwrite("size", &Box::size, "Full edge lengths (3 numbers).")
      .def_readwrite("yaw", &Box::yaw, "Rotation about z [rad].")
      .def("__repr__", [](const Box& b) {
        return "Box(center=" + vec_text(b.center) + ", size=" + vec_text(b.size) + ", yaw=" + std::to_string(b.yaw) + ")";
      });

  py::class_<Polygon>(m, "Polygon",
                      "A simple polygon in the x-y plane extruded over z in [z_min, z_max] (3-D world; "
                      "infinite prism in 2-D).")
      .def(py::init([](const std::vector<Eigen::Vector2d>& vertices, double z_min, double z_max) {
             return Polygon{vertices, z_min, z_max};
           }),
           py::arg("vertices"), py::arg("z_min") = 0.0, py::arg("z_max") = 0.0,
           "vertices: sequence of (x, y) pairs (either winding, no repeated closing vertex).")
      .def_readwrite("vertices", &Polygon::vertices, "The (x, y) vertices.")
      .def_readwrite("z_min", &Polygon::z_min, "Bottom of the prism [m] (3-D).")
      .def_readwrite("z_max", &Polygon::z_max, "Top of the prism [m] (3-D).")
      .def("__repr__", [](const Polygon& p) { return "Polygon(" + std::to_string(p.vertices.size()) + " vertices)"; });

  py::class_<Heightmap>(m, "Heightmap",
                        "Seafloor terrain from a grid of depths (3-D worlds only): depths[i][j] is the surface "
                        "height at (origin.x + j cell, origin.y + i cell); the solid between `base` and the "
                        "surface is inside.")
      .def(py::init([](const Eigen::Vector2d& origin, double cell, const std::vector<std::vector<double>>& depths,
                       std::optional<double> base) { return Heightmap{origin, cell, depths, base}; }),
           py::arg("origin"), py::arg("cell"), py::arg("depths"), py::arg("base") = py::none(),
           "origin: (x, y) of depths[0][0]; cell: spacing [m]; depths: rows (along y) of heights z; "
           "base: bottom of the solid (default 1 m below the lowest depth).")
      .def_readwrite("origin", &Heightmap::origin, "(x, y) of depths[0][0].")
      .def_readwrite("cell", &Heightmap::cell, "Grid spacing [m].")
      .def_readwrite("depths", &Heightmap::depths, "Rows of surface heights z [m].")
      .def_readwrite("base", &Heightmap::base, "Bottom of the solid, or None for the default.")
      .def("height", &Heightmap::height, py::arg("x"), py::arg("y"),
           "Surface height at (x, y) on the triangulated surface; NaN outside the footprint.")
      .def("resolved_base", &Heightmap::resolved_base, "base, or its default.");

  py::class_<World>(m, "World",
                    "The obstacle world and the vehicle radius, answering 'is the vehicle sphere free here / along "
                    "this segment' (touching counts as collision). In a 2-D world obstacles are infinite prisms "
                    "along z. Do not add() or remove() while a planner using this world runs in another thread.")
      .def(py::init<int, double>(), py::arg("dimension"), py::arg("vehicle_radius") = 0.0,
           "dimension: 2 (planar) or 3; vehicle_radius [m] >= 0.")
      .def(
          "add", [](World& w, const Obstacle& o) { return w.add(o); }, py::arg("obstacle"),
          "Add a Sphere, Box, Polygon or Heightmap; returns its id (never reused). Raises ValueError naming the "
          "field (e.g. 'radius: must be >= 0, got -1'); the world is then unchanged.")
      .def("remove", &World::remove, py::arg("id"), "Remove obstacle `id` (IndexError if there is none).")
      .def("__len__", &World::size, "Number of obstacles.")
      .def("__contains__", &World::contains, py::arg("id"), "True if obstacle `id` is in the world.")
      .def("obstacle", &World::obstacle, py::arg("id"), "A copy of obstacle `id` as it was added.")
      .def(
          "bounds",
          [](const World& w, std::size_t id) {
            const auto b = w.bounds(id);
            return DynBounds{Eigen::VectorXd(b.min()), Eigen::VectorXd(b.max())};
          },
          py::arg("id"), "Axis-aligned bounds (min, max) of obstacle `id` grown by the vehicle radius (3 numbers each).")
      .def_property_readonly("dimension", &World::dimension, "The world's dimension: 2 (planar) or 3.")
      .def_property_readonly("vehicle_radius", &World::vehicle_radius, "The vehicle sphere's radius [m].")
      .def(
          "point_free",
          [](const World& w, const Eigen::VectorXd& p) {
            return on_position(p, "p", [&](const auto& q) { return w.point_free(q); });
          },
          py::arg("p"), "True if the vehicle sphere at p (2 or 3 numbers) touches no obstacle.")
      .def(
          "segment_free",
          [](const World& w, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            if (a.size() != b.size()) throw std::invalid_argument("b: expected as many numbers as a");
            if (a.size() == 2) return w.segment_free(Eigen::Vector2d(a), Eigen::Vector2d(b));
            return on_position(a, "a", [&](const auto&) { return w.segment_free(Eigen::Vector3d(a), Eigen::Vector3d(b)); });
          },
          py::arg("a"), py::arg("b"), "True if the vehicle sphere swept along the segment a -> b touches no obstacle (exact).")
      .def(
          "point_free_fcl",
          [](const World& w, const Eigen::VectorXd& p) {
            return on_position(p, "p", [&](const auto& q) { return w.point_free_fcl(q); });
          },
          py::arg("p"), "point_free() answered by FCL (the slower reference path).")
      .def(
          "segment_free_fcl",
          [](const World& w, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
            if (a.size() != b.size()) throw std::invalid_argument("b: expected as many numbers as a");
            if (a.size() == 2) return w.segment_free_fcl(Eigen::Vector2d(a), Eigen::Vector2d(b));
            return on_position(a, "a", [&](const auto&) { return w.segment_free_fcl(Eigen::Vector3d(a), Eigen::Vector3d(b)); });
          },
          py::arg("a"), py::arg("b"), "segment_free() answered by FCL (the slower reference path).")
      .def("__repr__", [](const World& w) {
        return "World(dimension=" + std::to_string(w.dimension()) + ", " + std::to_string(w.size()) +
               " obstacles, vehicle_radius=" + std::to_string(w.vehicle_radius()) + ")";
      });
}

}  // namespace sbmpc::python
