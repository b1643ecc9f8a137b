#pragma once
/// \file
/// Shared pieces of the Python bindings (src/python/): the model-independent
/// Settings and Problem the Python side holds (dynamic-size vectors, checked
/// against the model's dimensions when a planner or controller uses them),
/// the Python-defined model (PythonModel: a C++ model type calling a Python
/// callable under the GIL, instantiated for a fixed list of dimensions), and
/// the dispatch from a Python model object to its C++ type.
///
/// Only the extension module includes this header (it needs pybind11).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sbmpc/base/model.hpp>
#include <sbmpc/base/problem.hpp>
#include <sbmpc/base/types.hpp>
#include <sbmpc/models/models.hpp>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace sbmpc::python {

namespace py = pybind11;

// ---------------------------------------------------------------------------
// Dimension checks: ValueError naming the field.
// ---------------------------------------------------------------------------

/// `v` as a Vec<N>. \throws std::invalid_argument "<field>: expected N numbers, got n".
template <int N>
[[nodiscard]] Vec<N> fixed(const Eigen::VectorXd& v, const std::string& field) {
  if (v.size() != N)
    throw std::invalid_argument(field + ": expected " + std::to_string(N) + " numbers, got " +
                                std::to_string(v.size()));
  return Vec<N>(v);
}

/// A pair (min, max) of dynamic vectors, the Python form of Bounds<N>.
using DynBounds = std::pair<Eigen::VectorXd, Eigen::VectorXd>;

template <int N>
[[nodiscard]] DynBounds dyn(const Bounds<N>& b) {
  return {Eigen::VectorXd(b.min), Eigen::VectorXd(b.max)};
}
template <int N>
[[nodiscard]] Bounds<N> fixed_bounds(const DynBounds& b, const std::string& field) {
  return {fixed<N>(b.first, field + ".min"), fixed<N>(b.second, field + ".max")};
}

// ---------------------------------------------------------------------------
// Settings and Problem without compile-time dimensions.
// ---------------------------------------------------------------------------

/// The Python `Settings`: every field of sbmpc::Settings, the grid as a dynamic vector.
struct AnySettings {
  int branching;
  std::optional<Eigen::VectorXd> grid_resolution;
  Integrator integrator;
  double integration_step;
  double control_period;
  double g_weight;
  double h_weight;
  std::size_t max_expansions;
  double time_limit;
  std::size_t max_graph_bytes;
  int max_refinements;
  std::size_t stall_expansions;
  bool keep_dormant_edges;

  /// The library's defaults (Table 4.2), grid empty (the model's).
  AnySettings() : AnySettings(Settings<1>{}) {}
  template <int S>
  explicit AnySettings(const Settings<S>& s)
      : branching(s.branching),
        integrator(s.integrator),
        integration_step(s.integration_step),
        control_period(s.control_period),
        g_weight(s.g_weight),
        h_weight(s.h_weight),
        max_expansions(s.max_expansions),
        time_limit(s.time_limit),
        max_graph_bytes(s.max_graph_bytes),
        max_refinements(s.max_refinements),
        stall_expansions(s.stall_expansions),
        keep_dormant_edges(s.keep_dormant_edges) {
    if (s.grid_resolution) grid_resolution = Eigen::VectorXd(*s.grid_resolution);
  }

  /// For a model with S state coordinates. \throws std::invalid_argument naming `settings.grid_resolution`.
  template <int S>
  [[nodiscard]] Settings<S> typed() const {
    Settings<S> s;
    s.branching = branching;
    if (grid_resolution) s.grid_resolution = fixed<S>(*grid_resolution, "settings.grid_resolution");
    s.integrator = integrator;
    s.integration_step = integration_step;
    s.control_period = control_period;
    s.g_weight = g_weight;
    s.h_weight = h_weight;
    s.max_expansions = max_expansions;
    s.time_limit = time_limit;
    s.max_graph_bytes = max_graph_bytes;
    s.max_refinements = max_refinements;
    s.stall_expansions = stall_expansions;
    s.keep_dormant_edges = keep_dormant_edges;
    return s;
  }
};

/// The Python `Problem`: sbmpc::Problem with dynamic vectors. Empty
/// input_change / start_input mean the library's defaults (plain sampling,
/// the centre of the sampled range).
struct AnyProblem {
  Eigen::VectorXd start;
  Eigen::VectorXd goal_position;
  double goal_radius = Goal<2>{}.radius;
  DynBounds state_bounds;
  DynBounds input_bounds;
  double start_time = 0.0;
  Eigen::VectorXd input_change;
  Eigen::VectorXd start_input;

  AnyProblem() = default;
  template <DynamicsModel M>
  explicit AnyProblem(const Problem<M>& p)
      : start(p.start),
        goal_position(p.goal.position),
        goal_radius(p.goal.radius),
        state_bounds(dyn(p.state_bounds)),
        input_bounds(dyn(p.input_bounds)),
        start_time(p.start_time),
        input_change(p.input_change),
        start_input(p.start_input) {}

  /// For model M. \throws std::invalid_argument naming the field (`problem.start`, ...).
  template <DynamicsModel M>
  [[nodiscard]] Problem<M> typed() const {
    Problem<M> p;
    p.start = fixed<M::state_dim>(start, "problem.start");
    p.goal.position = fixed<M::position_dim>(goal_position, "problem.goal_position");
    p.goal.radius = goal_radius;
    p.state_bounds = fixed_bounds<M::state_dim>(state_bounds, "problem.state_bounds");
    p.input_bounds = fixed_bounds<M::input_dim>(input_bounds, "problem.input_bounds");
    p.start_time = start_time;
    if (input_change.size() != 0) p.input_change = fixed<M::input_dim>(input_change, "problem.input_change");
    if (start_input.size() != 0) p.start_input = fixed<M::input_dim>(start_input, "problem.start_input");
    return p;
  }
};

// ---------------------------------------------------------------------------
// The Python-defined model.
// ---------------------------------------------------------------------------

/// What a PythonModel is made of (shared by its copies; immutable once built).
struct PythonModelData {
  int state_dim = 0, input_dim = 0, position_dim = 0;
  py::object derivative;              ///< callable (x, u) -> x' (numpy arrays in, any sequence out)
  std::vector<int> position_indices;  ///< position(x) = x[position_indices]
  DynBounds state_bounds, input_bounds;
  std::string name;
  /// Releases the callable with the GIL held (the planner may drop the last copy without it).
  ~PythonModelData() {
    if (derivative) {
      py::gil_scoped_acquire gil;
      derivative = py::object();
    }
  }
};

/// The Python `PythonModel` object: a handle on its data.
struct PythonModel {
  std::shared_ptr<PythonModelData> data;
};

/// The C++ model type behind a PythonModel with dimensions (S, I, P): every
/// derivative() acquires the GIL and calls the Python callable (slow: see the
/// README's "Python" section for the measured cost). position() and the
/// bounds are C++ only. The grid of "grid r" covers the position coordinates
/// only, as for every shipped model.
template <int S, int I, int P>
struct PyModel {
  static constexpr int state_dim = S;
  static constexpr int input_dim = I;
  static constexpr int position_dim = P;
  std::shared_ptr<const PythonModelData> data;
  std::array<int, P> at{};

  explicit PyModel(std::shared_ptr<const PythonModelData> d) : data(std::move(d)) {
    for (int i = 0; i < P; ++i) at[static_cast<std::size_t>(i)] = data->position_indices[static_cast<std::size_t>(i)];
  }

  [[nodiscard]] Vec<S> derivative(const Vec<S>& x, const Vec<I>& u) const {
    py::gil_scoped_acquire gil;
    py::array_t<double> xa(S, x.data());
    py::array_t<double> ua(I, u.data());
    const py::object r = data->derivative(xa, ua);
    Eigen::VectorXd v;
    try {
      v = r.cast<Eigen::VectorXd>();
    } catch (const py::cast_error&) {
      throw std::invalid_argument("derivative: must return a sequence of " + std::to_string(S) + " numbers, got " +
                                  std::string(py::str(py::type::handle_of(r).attr("__name__"))));
    }
    if (v.size() != S)
      throw std::invalid_argument("derivative: must return " + std::to_string(S) + " numbers, got " +
                                  std::to_string(v.size()));
    return Vec<S>(v);
  }
  [[nodiscard]] Vec<P> position(const Vec<S>& x) const {
    Vec<P> p;
    for (int i = 0; i < P; ++i) p[i] = x[at[static_cast<std::size_t>(i)]];
    return p;
  }
  [[nodiscard]] Bounds<S> default_state_bounds() const { return fixed_bounds<S>(data->state_bounds, "state_bounds"); }
  [[nodiscard]] Bounds<I> default_input_bounds() const { return fixed_bounds<I>(data->input_bounds, "input_bounds"); }
  [[nodiscard]] Vec<S> grid_resolution(double r) const {
    Vec<S> g = Vec<S>::Zero();
    for (const int i : at) g[i] = r;
    return g;
  }
};

/// The (state_dim, input_dim, position_dim) combinations PythonModel supports.
template <int S, int I, int P>
struct Dims {};
using PythonModelDims = std::tuple<Dims<3, 2, 2>, Dims<4, 2, 2>, Dims<6, 3, 3>, Dims<6, 6, 3>, Dims<12, 5, 3>>;

/// "(3, 2, 2), (4, 2, 2), ..." for error messages and docs.
[[nodiscard]] std::string python_model_dims_text();

/// Call f(PyModel<S, I, P>) for the handle's dimensions and return true, or return false.
template <class F>
bool with_python_model(const PythonModel& m, F&& f) {
  const PythonModelData& d = *m.data;
  return [&]<int... S, int... I, int... P>(std::tuple<Dims<S, I, P>...>) {
    return ((d.state_dim == S && d.input_dim == I && d.position_dim == P
                 ? (f(PyModel<S, I, P>(m.data)), true)
                 : false) ||
            ...);
  }(PythonModelDims{});
}

/// Call f(M) with a copy of the shipped model `model` is (Kinematic2D, ...) and
/// return true, or return false when it is none of them.
template <class F>
bool with_shipped_model(py::handle model, F&& f) {
  return [&]<DynamicsModel... M>(models::ModelList<M...>) {
    return ((py::isinstance<M>(model) ? (f(model.cast<M>()), true) : false) || ...);
  }(models::ShippedModels{});
}

/// The error for an object that is not a model.
[[nodiscard]] inline py::type_error not_a_model(const char* argument, py::handle model) {
  return py::type_error(std::string(argument) +
                        ": expected a model (Kinematic2D, Kinematic3D, NpsAuv2Decoupled, NpsAuv2Full or "
                        "PythonModel), got " +
                        std::string(py::str(py::type::handle_of(model).attr("__name__"))));
}

// The parts of the module, one per source file (src/python/*.cpp).
void bind_models(py::module_& m);
void bind_python_model(py::module_& m);
void bind_world(py::module_& m);
void bind_planner(py::module_& m);
void bind_controller(py::module_& m);
void bind_io(py::module_& m);

}  // namespace sbmpc::python
