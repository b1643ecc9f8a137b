// Settings, Problem and the planner (Sbmpo<M, collision::World> for the
// model's type): plan, on_world_changed / on_obstacles_added, replan, bind.
#include <sbmpc/python/bindings.hpp>

#include <sbmpc/collision/world.hpp>
#include <sbmpc/core/sbmpo.hpp>
#include <sbmpc/io/result.hpp>

#include <memory>
#include <mutex>
#include <string>

namespace sbmpc::python {
namespace {

using collision::World;

/// Copy keyword arguments onto a new T through its Python attributes
/// (so the attribute setters' checks apply); an unknown keyword is a TypeError.
template <class T>
T from_kwargs(const char* cls, const py::kwargs& kw) {
  py::object self = py::cast(T{});
  for (const auto& [key, value] : kw) {
    const std::string k = py::str(key);
    if (k.starts_with("_") || !py::hasattr(py::type::of(self), key))
      throw py::type_error(std::string(cls) + "(): unknown field '" + k + "'");
    py::setattr(self, key, value);
  }
  return self.cast<T>();
}

template <class M>
std::string model_name(const M& m) {
  if constexpr (requires { M::name; }) return std::string(M::name);
  else return m.data->name;
}

/// One region for a model with P position coordinates: (min, max) of P or 3 numbers (the first P are used).
template <int P>
Eigen::AlignedBox<double, P> region_of(const DynBounds& r) {
  auto take = [](const Eigen::VectorXd& v, const char* field) {
    if (v.size() != P && v.size() != 3)
      throw std::invalid_argument(std::string("region.") + field + ": expected " + std::to_string(P) +
                                  " (or 3) numbers, got " + std::to_string(v.size()));
    return Vec<P>(v.head<P>());
  };
  return {take(r.first, "min"), take(r.second, "max")};
}

class AnyPlanner {
 public:
  virtual ~AnyPlanner() = default;
  virtual io::Result plan(const AnyProblem& problem) = 0;
  virtual io::Result replan() = 0;
  virtual void on_world_changed(const DynBounds& region, double reach) = 0;
  virtual std::size_t on_obstacles_added(const DynBounds& region) = 0;
  virtual void bind(py::object world, const std::optional<AnySettings>& settings) = 0;
  [[nodiscard]] virtual AnySettings settings() const = 0;
  [[nodiscard]] virtual std::size_t node_count() const = 0;
  [[nodiscard]] virtual std::string check_invariants() const = 0;
  [[nodiscard]] virtual py::object world() const = 0;
  [[nodiscard]] virtual std::string model_name() const = 0;
};

/// The planner for model type M. Owns a copy of the model and holds a
/// reference on the Python World (kept alive as long as the planner).
/// Calls are serialised by a mutex taken after the GIL is released.
template <DynamicsModel M>
class TypedPlanner final : public AnyPlanner {
 public:
  TypedPlanner(M model, py::object world, const std::optional<AnySettings>& settings)
      : model_(std::move(model)),
        world_obj_(std::move(world)),
        world_(&world_obj_.cast<const World&>()),
        planner_(model_, *world_,
                 settings ? settings->typed<M::state_dim>() : sbmpc::default_settings(model_)) {}

  io::Result plan(const AnyProblem& problem) override {
    const Problem<M> p = problem.typed<M>();
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return result(planner_.plan(p));
  }
  io::Result replan() override {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return result(planner_.replan());
  }
  void on_world_changed(const DynBounds& region, double reach) override {
    const auto r = region_of<M::position_dim>(region);
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    planner_.on_world_changed(r, reach);
  }
  std::size_t on_obstacles_added(const DynBounds& region) override {
    const auto r = region_of<M::position_dim>(region);
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return planner_.on_obstacles_added(r);
  }
  void bind(py::object world, const std::optional<AnySettings>& settings) override {
    const World* w = &world.cast<const World&>();
    const std::optional<Settings<M::state_dim>> given =
        settings ? std::optional(settings->typed<M::state_dim>()) : std::nullopt;
    {
      // The GIL is released before waiting for a plan in another thread (which may need it).
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      planner_.bind(model_, *w, given ? *given : planner_.settings());  // throws before changing anything
      world_ = w;
    }
    world_obj_ = std::move(world);  // under the GIL: keeps the new world alive, releases the old one
  }
  [[nodiscard]] AnySettings settings() const override {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return AnySettings(planner_.settings());
  }
  [[nodiscard]] std::size_t node_count() const override {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return planner_.node_count();
  }
  [[nodiscard]] std::string check_invariants() const override {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    return planner_.check_invariants();
  }
  [[nodiscard]] py::object world() const override { return world_obj_; }
  [[nodiscard]] std::string model_name() const override { return python::model_name(model_); }

 private:
  [[nodiscard]] io::Result result(const Plan<M::state_dim, M::input_dim>& plan) const {
    const auto& s = planner_.settings();
    return io::make_result("", python::model_name(model_), plan, s.integrator, s.integration_step);
  }

  M model_;
  py::object world_obj_;
  const World* world_;
  Sbmpo<M, World> planner_;
  mutable std::mutex mutex_;
};

std::unique_ptr<AnyPlanner> make_planner(const py::object& model, const py::object& world,
                                         const std::optional<AnySettings>& settings) {
  if (!py::isinstance<World>(world))
    throw py::type_error("world: expected an sbmpc.World, got " +
                         std::string(py::str(py::type::handle_of(world).attr("__name__"))));
  std::unique_ptr<AnyPlanner> out;
  auto make = [&](auto m) { out = std::make_unique<TypedPlanner<decltype(m)>>(std::move(m), world, settings); };
  if (with_shipped_model(model, make)) return out;
  if (py::isinstance<PythonModel>(model) && with_python_model(model.cast<const PythonModel&>(), make)) return out;
  throw not_a_model("model", model);
}

AnyProblem default_problem_of(const py::object& model, const Eigen::VectorXd& start,
                              const Eigen::VectorXd& goal_position, double goal_radius) {
  std::optional<AnyProblem> out;
  auto make = [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    const Goal<M::position_dim> goal{fixed<M::position_dim>(goal_position, "goal_position"), goal_radius};
    out.emplace(sbmpc::default_problem(m, fixed<M::state_dim>(start, "start"), goal));
  };
  if (with_shipped_model(model, make)) return *out;
  if (py::isinstance<PythonModel>(model) && with_python_model(model.cast<const PythonModel&>(), make)) return *out;
  throw not_a_model("model", model);
}

}  // namespace

void bind_planner(py::module_& m) {
  py::class_<AnySettings>(m, "Settings",
                          "SBMPO tuning (Tables 4.2 / 4.7). Settings() gives the library's defaults (Table 4.2) with "
                          "the model's grid; model.default_settings() gives the model's own tuning. Keyword "
                          "arguments set fields, e.g. Settings(branching=20, time_limit=1.0).")
      .def(py::init([](const py::kwargs& kw) { return from_kwargs<AnySettings>("Settings", kw); }))
      .def_readwrite("branching", &AnySettings::branching, "B: Halton input samples per expansion.")
      .def_readwrite("grid_resolution", &AnySettings::grid_resolution,
                     "Grid cell size per state coordinate (<= 0: not gridded), or None for the model's grid.")
      .def_property(
          "integrator", [](const AnySettings& s) { return std::string(to_string(s.integrator)); },
          [](AnySettings& s, const std::string& text) {
            if (text == "euler") s.integrator = Integrator::euler;
            else if (text == "rk4") s.integrator = Integrator::rk4;
            else throw std::invalid_argument("integrator: unknown integrator '" + text + "' (euler, rk4)");
          },
          "'euler' (the dissertation's) or 'rk4'.")
      .def_readwrite("integration_step", &AnySettings::integration_step, "Model step inside an edge [s].")
      .def_readwrite("control_period", &AnySettings::control_period, "Duration of one edge (control update) [s].")
      .def_readwrite("g_weight", &AnySettings::g_weight, "Priority f = g_weight g + h_weight h.")
      .def_readwrite("h_weight", &AnySettings::h_weight, "Priority f = g_weight g + h_weight h.")
      .def_readwrite("max_expansions", &AnySettings::max_expansions, "Expansion limit (then limit_reached).")
      .def_readwrite("time_limit", &AnySettings::time_limit, "Wall-clock limit of a plan() call [s]; <= 0 disables it.")
      .def_readwrite("max_graph_bytes", &AnySettings::max_graph_bytes, "Memory budget of the search graph [bytes].")
      .def_readwrite("max_refinements", &AnySettings::max_refinements,
                     "Sample doublings allowed when the search runs dry (0: the dissertation's search).")
      .def_readwrite("stall_expansions", &AnySettings::stall_expansions,
                     "Also refine after this many expansions without coming closer to the goal (0: off).")
      .def_readwrite("keep_dormant_edges", &AnySettings::keep_dormant_edges,
                     "Keep the edges a world change can wake (True); False: the same plan in less memory, "
                     "and replan() after a world change plans afresh.")
      .def("__repr__", [](const AnySettings& s) {
        return "Settings(branching=" + std::to_string(s.branching) + ", integrator='" +
               std::string(to_string(s.integrator)) + "', integration_step=" + std::to_string(s.integration_step) +
               ", control_period=" + std::to_string(s.control_period) + ", g_weight=" + std::to_string(s.g_weight) +
               ", h_weight=" + std::to_string(s.h_weight) + ", time_limit=" + std::to_string(s.time_limit) + ")";
      });

  py::class_<AnyProblem>(m, "Problem",
                         "One planning query: start state, goal region (position, radius), state and input bounds "
                         "as (min, max) pairs. Vectors are checked against the model's dimensions when planned "
                         "(ValueError naming e.g. 'problem.start'). Usually made by sbmpc.default_problem().")
      .def(py::init([](const py::kwargs& kw) { return from_kwargs<AnyProblem>("Problem", kw); }))
      .def_readwrite("start", &AnyProblem::start, "Start state.")
      .def_readwrite("goal_position", &AnyProblem::goal_position, "Centre of the goal ball (position_dim numbers).")
      .def_readwrite("goal_radius", &AnyProblem::goal_radius, "Radius of the goal ball [m].")
      .def_readwrite("state_bounds", &AnyProblem::state_bounds, "(min, max) of the state.")
      .def_readwrite("input_bounds", &AnyProblem::input_bounds, "(min, max) of the input.")
      .def_readwrite("start_time", &AnyProblem::start_time, "Time of the start [s] (moving obstacles).")
      .def_readwrite("input_change", &AnyProblem::input_change,
                     "Delta-u sampling bound per input (empty: plain input sampling).")
      .def_readwrite("start_input", &AnyProblem::start_input, "Input in force at the start (empty: default).");

  m.def("default_problem", &default_problem_of, py::arg("model"), py::arg("start"), py::arg("goal_position"),
        py::arg("goal_radius") = Goal<2>{}.radius,
        "A Problem for `model` from `start` to the ball (goal_position, goal_radius) with the model's default "
        "bounds (Tables 4.5 / 4.6).");

  py::class_<AnyPlanner>(m, "Planner",
                         "The SBMPO planner for one model and world: Planner(model, world, settings=None) "
                         "(settings None: model.default_settings()). The planner copies the model and keeps the "
                         "world alive; the GIL is released while it plans, so several planners (one per thread) "
                         "run in parallel. Calls on one planner are serialised.")
      .def(py::init(&make_planner), py::arg("model"), py::arg("world"), py::arg("settings") = py::none())
      .def("plan", &AnyPlanner::plan, py::arg("problem"),
           "Plan `problem` from scratch; returns a Result (status 'success', 'no_path' or 'limit_reached'). "
           "Raises sbmpc.ProblemError (a ValueError naming the field) for an invalid problem.")
      .def("replan", &AnyPlanner::replan,
           "Continue the search on the current graph (after on_world_changed / on_obstacles_added); returns a Result.")
      .def("on_world_changed", &AnyPlanner::on_world_changed, py::arg("region"),
           py::arg("reach") = std::numeric_limits<double>::infinity(),
           "Obstacles changed inside region = (min, max) (position_dim or 3 numbers each, e.g. world.bounds(id)): "
           "re-derive the edges of expanded nodes within `reach` of it. Call replan() next.")
      .def("on_obstacles_added", &AnyPlanner::on_obstacles_added, py::arg("region"),
           "Obstacles were only added inside region = (min, max): re-derive only the edges that come near it "
           "(cheaper than on_world_changed). Returns the number of nodes re-derived. Call replan() next.")
      .def("bind", &AnyPlanner::bind, py::arg("world"), py::arg("settings") = py::none(),
           "Use another world (and settings, None: keep them), keeping the workspace; the graph is discarded.")
      .def_property_readonly("settings", &AnyPlanner::settings, "The settings in use (grid resolved).")
      .def_property_readonly("world", &AnyPlanner::world, "The World planned in.")
      .def_property_readonly("model_name", &AnyPlanner::model_name, "The model's name.")
      .def("node_count", &AnyPlanner::node_count, "Nodes currently in the search graph.")
      .def("check_invariants", &AnyPlanner::check_invariants,
           "Debug check of the graph invariants that make plans executable: '' when they hold, else the first "
           "violation.");
}

}  // namespace sbmpc::python
