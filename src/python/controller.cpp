// The receding-horizon controller (control::RecedingHorizon<M>, Algorithm 1):
// Controller(model, problem, settings, vehicle_radius, options).step(x, t, known).
#include <sbmpc/python/bindings.hpp>

#include <sbmpc/control/receding_horizon.hpp>
#include <sbmpc/io/result.hpp>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace sbmpc::python {
namespace {

/// An obstacle as the controller learns it (control::KnownObstacle without the dimension).
struct AnyKnownObstacle {
  std::size_t id = 0;
  collision::Obstacle shape;
  Eigen::VectorXd velocity;  ///< empty: fixed
  double time = 0.0;
};

/// What one step decided (control::RecedingHorizon::Command, flattened).
struct AnyCommand {
  Eigen::VectorXd input;
  double duration = 0.0;
  bool stuck = false;
  double t = 0.0;
  std::string mode, status;
  bool planned = false;
  double planning_time_s = 0.0;
  std::size_t expansions = 0, reused_nodes = 0, rederived_nodes = 0, known_obstacles = 0;
  bool bare_radius = false, over_budget = false, retried = false;
  Eigen::VectorXd current_estimate;
  double cost = 0.0;
  Eigen::MatrixXd horizon;  ///< rows: the plan's positions at its control boundaries
};

class AnyController {
 public:
  virtual ~AnyController() = default;
  virtual AnyCommand step(const Eigen::VectorXd& x, double t, const std::vector<AnyKnownObstacle>& known) = 0;
  [[nodiscard]] virtual io::Result plan() const = 0;
  [[nodiscard]] virtual double plan_start() const = 0;
  [[nodiscard]] virtual Eigen::VectorXd current_estimate() const = 0;
  [[nodiscard]] virtual control::ControllerOptions options() const = 0;
};

template <PositionSliceModel M>
class TypedController final : public AnyController {
 public:
  static constexpr int P = M::position_dim;
  TypedController(const M& model, const AnyProblem& problem, const std::optional<AnySettings>& settings,
                  double vehicle_radius, const control::ControllerOptions& options)
      : settings_(settings ? settings->typed<M::state_dim>() : sbmpc::default_settings(model)),
        rh_(model, problem.typed<M>(), settings_, vehicle_radius, options) {}

  AnyCommand step(const Eigen::VectorXd& x, double t, const std::vector<AnyKnownObstacle>& known) override {
    const Vec<M::state_dim> state = fixed<M::state_dim>(x, "measured_state");
    std::vector<control::KnownObstacle<P>> obstacles;
    obstacles.reserve(known.size());
    for (std::size_t i = 0; i < known.size(); ++i) {
      const auto& k = known[i];
      Vec<P> v = Vec<P>::Zero();
      if (k.velocity.size() != 0) v = fixed<P>(k.velocity, "known_obstacles[" + std::to_string(i) + "].velocity");
      obstacles.push_back({k.id, k.shape, v, k.time});
    }
    typename control::RecedingHorizon<M>::Command c;
    {
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      c = rh_.step(state, t, obstacles);
    }
    AnyCommand out;
    out.input = c.input;
    out.duration = c.duration;
    out.stuck = c.stuck;
    const auto& r = c.report;
    out.t = r.t;
    out.mode = control::to_string(r.mode);
    out.status = to_string(r.status);
    out.planned = r.planned;
    out.planning_time_s = r.planning_time_s;
    out.expansions = r.expansions;
    out.reused_nodes = r.reused_nodes;
    out.rederived_nodes = r.rederived_nodes;
    out.known_obstacles = r.known_obstacles;
    out.bare_radius = r.bare_radius;
    out.over_budget = r.over_budget;
    out.retried = r.retried;
    out.current_estimate = r.current_estimate;
    out.cost = r.cost;
    out.horizon.resize(static_cast<Eigen::Index>(r.horizon.size()), P);
    for (std::size_t i = 0; i < r.horizon.size(); ++i) out.horizon.row(static_cast<Eigen::Index>(i)) = r.horizon[i].transpose();
    return out;
  }
  [[nodiscard]] io::Result plan() const override {
    std::lock_guard lock(mutex_);
    return io::make_result("", std::string(M::name), rh_.plan(), settings_.integrator, settings_.integration_step);
  }
  [[nodiscard]] double plan_start() const override { return rh_.plan_start(); }
  [[nodiscard]] Eigen::VectorXd current_estimate() const override { return rh_.current_estimate(); }
  [[nodiscard]] control::ControllerOptions options() const override { return rh_.options(); }

 private:
  Settings<M::state_dim> settings_;
  control::RecedingHorizon<M> rh_;
  mutable std::mutex mutex_;
};

std::unique_ptr<AnyController> make_controller(const py::object& model, const AnyProblem& problem,
                                               const std::optional<AnySettings>& settings, double vehicle_radius,
                                               const std::optional<control::ControllerOptions>& options) {
  std::unique_ptr<AnyController> out;
  const control::ControllerOptions o = options.value_or(control::ControllerOptions{});
  if (with_shipped_model(model, [&](const auto& m) {
        out = std::make_unique<TypedController<std::decay_t<decltype(m)>>>(m, problem, settings, vehicle_radius, o);
      }))
    return out;
  if (py::isinstance<PythonModel>(model))
    throw py::type_error("model: the Controller takes a shipped model (Kinematic2D, Kinematic3D, NpsAuv2Decoupled, "
                         "NpsAuv2Full); PythonModel plans through sbmpc.Planner only");
  throw not_a_model("model", model);
}

}  // namespace

void bind_controller(py::module_& m) {
  using O = control::ControllerOptions;
  py::class_<O>(m, "ControllerOptions", "Tuning of the receding-horizon controller (defaults: the robust loop).")
      .def(py::init<>())
      .def_readwrite("reuse", &O::reuse, "Re-root the previous search when the measured state is exact.")
      .def_readwrite("reroot_tolerance", &O::reroot_tolerance, "Max per-coordinate |measured - node| still exact.")
      .def_readwrite("estimate_current", &O::estimate_current, "Estimate a uniform current from the drift.")
      .def_readwrite("current_gain", &O::current_gain, "Fraction of the drift correction applied per step.")
      .def_readwrite("clearance", &O::clearance, "Margin added to the vehicle radius while planning [m].")
      .def_readwrite("bare_radius_fallback", &O::bare_radius_fallback,
                     "A start inside the margin plans with the bare radius.")
      .def_readwrite("predict_motion", &O::predict_motion, "False: moving obstacles planned as a snapshot.")
      .def_readwrite("replan_period", &O::replan_period, "> 0: apply at most this long before replanning [s].")
      .def_readwrite("replan_budget", &O::replan_budget, "Wall-clock limit per planner call [s]; <= 0: none.")
      .def_readwrite("replan_expansions", &O::replan_expansions, "Expansion limit per planner call.")
      .def_readwrite("retry_branching", &O::retry_branching, "B of the dense retry after no_path (0: none).")
      .def_readwrite("measure_fresh", &O::measure_fresh, "On reroot steps also run a fresh search for comparison.")
      .def_readwrite("input_change", &O::input_change, "Delta-u bound per input (empty: plain sampling).");

  py::class_<AnyKnownObstacle>(m, "KnownObstacle",
                               "An obstacle as the controller knows it: a stable caller-chosen id, its shape "
                               "(Sphere, Box, Polygon, Heightmap) at time `time`, and its velocity.")
      .def(py::init([](std::size_t id, const collision::Obstacle& shape, std::optional<Eigen::VectorXd> velocity,
                       double time) { return AnyKnownObstacle{id, shape, velocity.value_or(Eigen::VectorXd()), time}; }),
           py::arg("id"), py::arg("shape"), py::arg("velocity") = py::none(), py::arg("time") = 0.0,
           "velocity: position_dim numbers (None: fixed).")
      .def_readwrite("id", &AnyKnownObstacle::id, "The caller's stable id of the obstacle.")
      .def_readwrite("shape", &AnyKnownObstacle::shape, "The obstacle at time `time`.")
      .def_readwrite("velocity", &AnyKnownObstacle::velocity, "Velocity (empty: fixed).")
      .def_readwrite("time", &AnyKnownObstacle::time, "Time at which `shape` gives the pose [s].");

  py::class_<AnyCommand>(m, "Command",
                         "One controller decision: apply `input` for `duration` seconds (unless `stuck`), and the "
                         "step's report (mode, status, planning_time_s, expansions, ...).")
      .def_readonly("input", &AnyCommand::input, "The input to apply.")
      .def_readonly("duration", &AnyCommand::duration, "How long to apply it [s].")
      .def_readonly("stuck", &AnyCommand::stuck, "Nothing safe to apply: input and duration are meaningless.")
      .def_readonly("t", &AnyCommand::t, "The step's time [s].")
      .def_readonly("mode", &AnyCommand::mode, "'fresh', 'reroot', 'fallback' or 'stuck'.")
      .def_readonly("status", &AnyCommand::status, "Status of the planner call.")
      .def_readonly("planned", &AnyCommand::planned, "The planner was called.")
      .def_readonly("planning_time_s", &AnyCommand::planning_time_s, "Wall clock of reroot + update + search [s].")
      .def_readonly("expansions", &AnyCommand::expansions, "Expansions of the planner call.")
      .def_readonly("reused_nodes", &AnyCommand::reused_nodes, "Nodes kept by re-rooting.")
      .def_readonly("rederived_nodes", &AnyCommand::rederived_nodes, "Nodes re-derived for new obstacles.")
      .def_readonly("known_obstacles", &AnyCommand::known_obstacles, "Obstacles known at this step.")
      .def_readonly("bare_radius", &AnyCommand::bare_radius, "Planned without the clearance.")
      .def_readonly("over_budget", &AnyCommand::over_budget, "The planner hit its budget.")
      .def_readonly("retried", &AnyCommand::retried, "The dense retry ran.")
      .def_readonly("current_estimate", &AnyCommand::current_estimate, "Current estimate (position_dim numbers).")
      .def_readonly("cost", &AnyCommand::cost, "Cost of the plan used (success only).")
      .def_readonly("horizon", &AnyCommand::horizon, "The plan's positions at its control boundaries (rows).");

  py::class_<AnyController>(m, "Controller",
                            "The receding-horizon SBMPC controller (Algorithm 1): Controller(model, problem, "
                            "settings=None, vehicle_radius=0.0, options=None). step(measured_state, t, "
                            "known_obstacles) returns the Command to apply until the next call. Shipped models "
                            "only. The GIL is released during a step.")
      .def(py::init(&make_controller), py::arg("model"), py::arg("problem"), py::arg("settings") = py::none(),
           py::arg("vehicle_radius") = 0.0, py::arg("options") = py::none())
      .def("step", &AnyController::step, py::arg("measured_state"), py::arg("t"),
           py::arg("known_obstacles") = std::vector<AnyKnownObstacle>{},
           "One control decision at time t from the measured state, knowing the obstacles in "
           "`known_obstacles` (a list of KnownObstacle; ids missing from the list are forgotten). "
           "Raises ValueError for an obstacle the world rejects.")
      .def_property_readonly("plan", &AnyController::plan, "The plan being followed (a Result; controls relative to plan_start).")
      .def_property_readonly("plan_start", &AnyController::plan_start, "Time the followed plan started [s].")
      .def_property_readonly("current_estimate", &AnyController::current_estimate, "The current estimate.")
      .def_property_readonly("options", &AnyController::options, "The controller's options (a copy).");
}

}  // namespace sbmpc::python
