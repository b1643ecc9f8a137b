// PythonModel: a vehicle model whose derivative is a Python callable, for
// prototyping. The planner calls it under the GIL at every integration step,
// so it is much slower than a C++ model (README, "Python").
#include <sbmpc/python/bindings.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace sbmpc::python {

std::string python_model_dims_text() {
  std::string s;
  [&]<int... S, int... I, int... P>(std::tuple<Dims<S, I, P>...>) {
    ((s += (s.empty() ? "" : ", ") + ("(" + std::to_string(S) + ", " + std::to_string(I) + ", " + std::to_string(P) + ")")),
     ...);
  }(PythonModelDims{});
  return s;
}

namespace {

PythonModel make_python_model(int state_dim, int input_dim, int position_dim, py::object derivative,
                              std::optional<std::vector<int>> position_indices, std::optional<DynBounds> state_bounds,
                              const DynBounds& input_bounds, std::string name) {
  auto d = std::make_shared<PythonModelData>();
  d->state_dim = state_dim;
  d->input_dim = input_dim;
  d->position_dim = position_dim;
  d->name = std::move(name);
  if (!PyCallable_Check(derivative.ptr())) throw py::type_error("derivative: must be callable (x, u) -> x'");
  d->derivative = std::move(derivative);
  if (position_indices) {
    d->position_indices = *position_indices;
  } else {
    for (int i = 0; i < position_dim; ++i) d->position_indices.push_back(i);
  }
  if (static_cast<int>(d->position_indices.size()) != position_dim)
    throw std::invalid_argument("position_indices: expected " + std::to_string(position_dim) + " indices, got " +
                                std::to_string(d->position_indices.size()));
  for (const int i : d->position_indices)
    if (i < 0 || i >= state_dim)
      throw std::invalid_argument("position_indices: index " + std::to_string(i) + " outside [0, " +
                                  std::to_string(state_dim) + ")");
  constexpr double inf = std::numeric_limits<double>::infinity();
  d->state_bounds = state_bounds ? *state_bounds
                                 : DynBounds{Eigen::VectorXd::Constant(state_dim, -inf), Eigen::VectorXd::Constant(state_dim, inf)};
  d->input_bounds = input_bounds;
  auto check = [](const DynBounds& b, int n, const std::string& field) {
    if (b.first.size() != n || b.second.size() != n)
      throw std::invalid_argument(field + ": expected (min, max) of " + std::to_string(n) + " numbers each, got " +
                                  std::to_string(b.first.size()) + " and " + std::to_string(b.second.size()));
    for (int i = 0; i < n; ++i)
      if (!(b.first[i] <= b.second[i]))
        throw std::invalid_argument(field + ".min[" + std::to_string(i) + "]: greater than " + field + ".max[" +
                                    std::to_string(i) + "]");
  };
  check(d->state_bounds, state_dim, "state_bounds");
  check(d->input_bounds, input_dim, "input_bounds");
  for (int i = 0; i < input_dim; ++i)
    if (!std::isfinite(d->input_bounds.first[i]) || !std::isfinite(d->input_bounds.second[i]))
      throw std::invalid_argument("input_bounds: must be finite (SBMPO samples inputs in them)");
  PythonModel m{d};
  if (!with_python_model(m, [](const auto&) {}))
    throw std::invalid_argument("state_dim, input_dim, position_dim: (" + std::to_string(state_dim) + ", " +
                                std::to_string(input_dim) + ", " + std::to_string(position_dim) +
                                ") is not a compiled combination; PythonModel supports " + python_model_dims_text());
  return m;
}

/// Call f(PyModel<S, I, P>) for `m` (always one of the compiled combinations).
template <class F>
auto visit(const PythonModel& m, F&& f) {
  using R = decltype(f(PyModel<3, 2, 2>(m.data)));
  std::optional<R> out;
  (void)with_python_model(m, [&](const auto& typed) { out.emplace(f(typed)); });
  return std::move(*out);
}

}  // namespace

void bind_python_model(py::module_& m) {
  const std::string dims = python_model_dims_text();
  py::class_<PythonModel>(m, "PythonModel",
                          ("A model defined in Python, for prototyping: derivative(x, u) -> x' is a Python callable "
                           "called (under the GIL) at every integration step of the search, so planning is much "
                           "slower than with a C++ model (see the README's Python section for the measured factor). "
                           "Plan with it through sbmpc.Planner like any model. Supported (state_dim, input_dim, "
                           "position_dim): " +
                           dims + "; others raise ValueError. The grid of one resolution r covers the position "
                                  "coordinates only, and default_settings() is Table 4.2's.")
                              .c_str())
      .def(py::init(&make_python_model), py::arg("state_dim"), py::arg("input_dim"), py::arg("position_dim"),
           py::kw_only(), py::arg("derivative"), py::arg("position_indices") = py::none(),
           py::arg("state_bounds") = py::none(), py::arg("input_bounds"), py::arg("name") = "python",
           "derivative: callable (x, u) -> x' taking two numpy arrays and returning state_dim numbers; "
           "position_indices: which state coordinates are the position (default 0 .. position_dim-1); "
           "state_bounds: (min, max), default unbounded; input_bounds: (min, max), finite (required).")
      .def_property_readonly("state_dim", [](const PythonModel& p) { return p.data->state_dim; }, "Number of state coordinates.")
      .def_property_readonly("input_dim", [](const PythonModel& p) { return p.data->input_dim; }, "Number of input coordinates.")
      .def_property_readonly("position_dim", [](const PythonModel& p) { return p.data->position_dim; },
                             "Number of position coordinates.")
      .def_property_readonly("position_indices", [](const PythonModel& p) { return p.data->position_indices; },
                             "The state coordinates that form the position.")
      .def_property_readonly("name", [](const PythonModel& p) { return p.data->name; }, "The model's name.")
      .def(
          "derivative",
          [](const PythonModel& p, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            return visit(p, [&](const auto& t) {
              using T = std::decay_t<decltype(t)>;
              return Eigen::VectorXd(t.derivative(fixed<T::state_dim>(x, "x"), fixed<T::input_dim>(u, "u")));
            });
          },
          py::arg("x"), py::arg("u"), "The callable's x' as the planner sees it (checked, as a numpy array).")
      .def(
          "position",
          [](const PythonModel& p, const Eigen::VectorXd& x) {
            return visit(p, [&](const auto& t) {
              using T = std::decay_t<decltype(t)>;
              return Eigen::VectorXd(t.position(fixed<T::state_dim>(x, "x")));
            });
          },
          py::arg("x"), "x[position_indices].")
      .def("default_state_bounds", [](const PythonModel& p) { return p.data->state_bounds; }, "(min, max) state bounds.")
      .def("default_input_bounds", [](const PythonModel& p) { return p.data->input_bounds; }, "(min, max) input bounds.")
      .def(
          "default_settings",
          [](const PythonModel& p) { return visit(p, [](const auto& t) { return AnySettings(sbmpc::default_settings(t)); }); },
          "Table 4.2's settings with a 0.1 m grid on the position coordinates.")
      .def(
          "grid_resolution",
          [](const PythonModel& p, double r) {
            return visit(p, [&](const auto& t) { return Eigen::VectorXd(t.grid_resolution(r)); });
          },
          py::arg("r"), "Grid cell sizes for resolution r: r on the position coordinates, 0 (not gridded) elsewhere.")
      .def("__repr__", [](const PythonModel& p) {
        return "PythonModel('" + p.data->name + "', state_dim=" + std::to_string(p.data->state_dim) +
               ", input_dim=" + std::to_string(p.data->input_dim) + ", position_dim=" +
               std::to_string(p.data->position_dim) + ")";
      });
  py::list combos;
  [&]<int... S, int... I, int... P>(std::tuple<Dims<S, I, P>...>) { (combos.append(py::make_tuple(S, I, P)), ...); }(
      PythonModelDims{});
  m.attr("PYTHON_MODEL_DIMS") = combos;
}

}  // namespace sbmpc::python
