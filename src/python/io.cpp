// Scenario files and results: Scenario (parsed once), Result (sbmpc-result/1),
// Controls (a control sequence), Run (sbmpc-run/1), and the file-level
// operations behind sbmpc.plan / simulate / run (io::plan_scenario,
// io::simulate_scenario, io::run_scenario), with the GIL released.
#include <sbmpc/python/bindings.hpp>

#include <sbmpc/io/closed_loop.hpp>
#include <sbmpc/io/result.hpp>
#include <sbmpc/io/run.hpp>
#include <sbmpc/io/scenario.hpp>
#include <sbmpc/io/view.hpp>

#include <string>
#include <utility>
#include <vector>

namespace sbmpc::python {
namespace {

using namespace pybind11::literals;

/// A parsed scenario and the warnings its parsing gave.
struct PyScenario {
  io::Scenario scenario;
  std::vector<std::string> warnings;
};

io::ParseOptions options(bool strict) { return io::ParseOptions{.strict = strict}; }

std::vector<std::string> messages(const std::vector<io::ParseWarning>& w) {
  std::vector<std::string> out;
  for (const auto& x : w) out.push_back(x.message);
  return out;
}

PyScenario load(const std::string& path, bool strict) {
  std::vector<io::ParseWarning> w;
  io::Scenario s = io::load_scenario(path, options(strict), &w);
  return {std::move(s), messages(w)};
}

PyScenario parse(const std::string& text, bool strict) {
  std::vector<io::ParseWarning> w;
  io::Scenario s = io::parse_scenario(text, options(strict), &w);
  return {std::move(s), messages(w)};
}

int input_dim(const io::Scenario& s) {
  return s.visit([](const auto& t) { return std::decay_t<decltype(t)>::Model::input_dim; });
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// Rows of equal-length vectors as a (rows, n) numpy array (n = `cols` when there are no rows).
template <class Rows, class Get>
py::array_t<double> matrix(const Rows& rows, Eigen::Index cols, Get get) {
  if (!rows.empty()) cols = get(rows.front()).size();
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(cols)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::VectorXd& v = get(rows[i]);
    for (Eigen::Index j = 0; j < cols; ++j) m(static_cast<py::ssize_t>(i), j) = v[j];
  }
  return a;
}
template <class Rows, class Get>
py::array_t<double> column(const Rows& rows, Get get) {
  py::array_t<double> a(static_cast<py::ssize_t>(rows.size()));
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < rows.size(); ++i) m(static_cast<py::ssize_t>(i)) = get(rows[i]);
  return a;
}

/// numpy array of member `key` of every entry of the JSON list `entries`.
py::object array_of(const py::object& entries, const char* key) {
  py::list rows;
  for (const auto& e : entries) rows.append(e[key]);
  return py::module_::import("numpy").attr("array")(rows, "dtype"_a = "float64");
}

io::ControlSequence controls_of(const io::Result& r) { return {r.integrator, r.integration_step, r.controls}; }

}  // namespace

void bind_io(py::module_& m) {
  py::register_exception<io::ScenarioError>(m, "ScenarioError", PyExc_ValueError)
      .doc() = "A rejected scenario, controls or result document: the message starts with the offending field "
               "(e.g. 'obstacles[3].radius: must be >= 0, got -1'), as from the sbmpc command line.";
  py::register_exception<ProblemError>(m, "ProblemError", PyExc_ValueError)
      .doc() = "An invalid planning problem or settings (start in collision, goal outside the bounds, ...): the "
               "message starts with the field (e.g. 'start.state: ...').";

  py::class_<PyScenario>(m, "Scenario",
                         "A scenario (sbmpc-scenario/1) parsed and validated once, world built; made by "
                         "sbmpc.load_scenario(path or dict).")
      .def_property_readonly("name", [](const PyScenario& s) { return s.scenario.name(); }, "The scenario's name.")
      .def_property_readonly("model", [](const PyScenario& s) { return std::string(s.scenario.model()); },
                             "The `model` name.")
      .def_property_readonly("position_dim", [](const PyScenario& s) { return s.scenario.position_dim(); },
                             "The model's number of position coordinates (2 or 3).")
      .def_property_readonly("input_dim", [](const PyScenario& s) { return input_dim(s.scenario); },
                             "The model's number of inputs.")
      .def_readonly("warnings", &PyScenario::warnings, "Unknown-field warnings of the parse (strict=False).")
      .def("to_json", [](const PyScenario& s) { return io::scenario_to_json(s.scenario); },
           "The scenario serialised from its typed values (parses back to equal values).")
      .def("__repr__", [](const PyScenario& s) {
        return "Scenario('" + s.scenario.name() + "', model=" + std::string(s.scenario.model()) + ")";
      });
  m.def("_load_scenario", &load, py::arg("path"), py::arg("strict") = false);
  m.def("_parse_scenario", &parse, py::arg("text"), py::arg("strict") = false);

  py::class_<io::Result>(m, "Result",
                         "A plan or a simulation (the sbmpc-result/1 document). Arrays are numpy: trajectory "
                         "(one row per integration step: the state), times, controls (one row per control: the "
                         "input), control_times, control_durations. to_dict() is the document as the command line "
                         "writes it.")
      .def_readonly("scenario", &io::Result::scenario, "The scenario's name.")
      .def_readonly("model", &io::Result::model, "The model's name.")
      .def_property_readonly("status", [](const io::Result& r) { return std::string(io::to_string(r.status)); },
                             "'success', 'no_path', 'limit_reached' or 'simulated'.")
      .def_property_readonly("integrator", [](const io::Result& r) { return std::string(to_string(r.integrator)); },
                             "'euler' or 'rk4'.")
      .def_readonly("integration_step", &io::Result::integration_step, "Integration step [s].")
      .def_readonly("cost", &io::Result::cost, "Path cost (simulated: the distance travelled).")
      .def_readonly("path_length", &io::Result::path_length, "Length of the trajectory's positions [m].")
      .def_readonly("planning_time_s", &io::Result::planning_time_s, "Wall-clock planning time [s].")
      .def_readonly("expansions", &io::Result::expansions, "Priority-queue pops.")
      .def_readonly("nodes", &io::Result::nodes, "Nodes in the search graph.")
      .def_readonly("refinements", &io::Result::refinements, "Sample doublings the search made.")
      .def_property_readonly(
          "trajectory",
          [](const io::Result& r) { return matrix(r.trajectory, 0, [](const io::StateRecord& s) -> const Eigen::VectorXd& { return s.state; }); },
          "States at every integration step, shape (steps, state_dim).")
      .def_property_readonly("times", [](const io::Result& r) { return column(r.trajectory, [](const io::StateRecord& s) { return s.t; }); },
                             "Time of each trajectory row [s].")
      .def_property_readonly(
          "controls",
          [](const io::Result& r) { return matrix(r.controls, 0, [](const io::ControlRecord& c) -> const Eigen::VectorXd& { return c.input; }); },
          "Inputs of the piecewise-constant controls, shape (controls, input_dim).")
      .def_property_readonly("control_times", [](const io::Result& r) { return column(r.controls, [](const io::ControlRecord& c) { return c.t; }); },
                             "Start time of each control [s].")
      .def_property_readonly("control_durations",
                             [](const io::Result& r) { return column(r.controls, [](const io::ControlRecord& c) { return c.duration; }); },
                             "Duration of each control [s].")
      .def_property_readonly(
          "violation",
          [](const io::Result& r) -> py::object {
            if (!r.simulation || !r.simulation->violation) return py::none();
            py::dict d;
            d["t"] = r.simulation->violation->t;
            d["kind"] = std::string(io::to_string(r.simulation->violation->kind));
            return d;
          },
          "Simulated results: the first violation {'t', 'kind'} ('obstacle', 'state_bounds', 'input_bounds'), or None.")
      .def_property_readonly(
          "goal_reached",
          [](const io::Result& r) -> py::object {
            if (!r.simulation) return py::none();
            return py::bool_(r.simulation->goal_reached);
          },
          "Simulated results: a position before any violation is in the goal region (None for plans).")
      .def("to_json", &io::result_to_json, "The sbmpc-result/1 document as the command line writes it.")
      .def("to_dict", [](const io::Result& r) { return json_loads(io::result_to_json(r)); },
           "The sbmpc-result/1 document as a dict (json.loads of to_json()).")
      .def("write", [](const io::Result& r, const std::string& path) { io::write_result(r, path); }, py::arg("path"),
           "Write the document to `path` atomically.")
      .def("__repr__", [](const io::Result& r) {
        return "Result(" + std::string(io::to_string(r.status)) + ", cost=" + std::to_string(r.cost) + ", " +
               std::to_string(r.controls.size()) + " controls, " + std::to_string(r.trajectory.size()) + " states)";
      });
  m.def("load_result", [](const std::string& path) { return io::load_result(path); }, py::arg("path"),
        "Read a result file (sbmpc-result/1). Raises ScenarioError naming the field.");

  py::class_<io::ControlSequence>(m, "Controls", "An open-loop control sequence (controls, integrator, step).")
      .def_property_readonly("integrator", [](const io::ControlSequence& c) { return std::string(to_string(c.integrator)); },
                             "'euler' or 'rk4'.")
      .def_readonly("integration_step", &io::ControlSequence::integration_step, "Integration step [s].")
      .def_property_readonly(
          "inputs",
          [](const io::ControlSequence& c) { return matrix(c.controls, 0, [](const io::ControlRecord& r) -> const Eigen::VectorXd& { return r.input; }); },
          "Inputs, shape (controls, input_dim).")
      .def_property_readonly("durations", [](const io::ControlSequence& c) { return column(c.controls, [](const io::ControlRecord& r) { return r.duration; }); },
                             "Durations [s].");
  m.def(
      "_load_controls",
      [](const std::string& path, const PyScenario& s, bool strict) {
        return io::load_controls(path, input_dim(s.scenario), options(strict));
      },
      py::arg("path"), py::arg("scenario"), py::arg("strict") = false);
  m.def(
      "_parse_controls",
      [](const std::string& text, const PyScenario& s, bool strict) {
        return io::parse_controls(text, input_dim(s.scenario), options(strict));
      },
      py::arg("text"), py::arg("scenario"), py::arg("strict") = false);
  m.def("_controls_of", &controls_of, py::arg("result"));

  m.def(
      "_plan",
      [](const PyScenario& s) {
        py::gil_scoped_release release;
        return io::plan_scenario(s.scenario);
      },
      py::arg("scenario"));
  m.def(
      "_simulate",
      [](const PyScenario& s, const io::ControlSequence& c) {
        py::gil_scoped_release release;
        return io::simulate_scenario(s.scenario, c);
      },
      py::arg("scenario"), py::arg("controls"));

  py::class_<io::RunOutcome>(m, "Run",
                             "A closed-loop run (the sbmpc-run/1 document): status ('goal_reached', 'collision', "
                             "'state_bounds', 'timeout', 'stuck'), to_dict(), and numpy views of the plant's "
                             "trajectory and the applied controls.")
      .def_property_readonly("status", [](const io::RunOutcome& r) { return std::string(control::to_string(r.status)); },
                             "How the run ended.")
      .def("to_json", [](const io::RunOutcome& r) { return r.json; }, "The sbmpc-run/1 document as `sbmpc run` writes it.")
      .def("to_dict", [](const io::RunOutcome& r) { return json_loads(r.json); }, "The sbmpc-run/1 document as a dict.")
      .def_property_readonly(
          "trajectory", [](const io::RunOutcome& r) { return array_of(json_loads(r.json)["trajectory"], "state"); },
          "The plant's state after every integration step, shape (steps, state_dim).")
      .def_property_readonly(
          "times", [](const io::RunOutcome& r) { return array_of(json_loads(r.json)["trajectory"], "t"); },
          "Time of each trajectory row [s].")
      .def_property_readonly(
          "controls", [](const io::RunOutcome& r) { return array_of(json_loads(r.json)["controls"], "input"); },
          "Inputs applied, shape (controls, input_dim).")
      .def_property_readonly(
          "control_durations",
          [](const io::RunOutcome& r) { return array_of(json_loads(r.json)["controls"], "duration"); },
          "Duration of each applied control [s].")
      .def("write", [](const io::RunOutcome& r, const std::string& path) { io::write_run(r, path); }, py::arg("path"),
           "Write the document to `path` atomically.")
      .def("__repr__", [](const io::RunOutcome& r) { return "Run(" + std::string(control::to_string(r.status)) + ")"; });
  m.def(
      "_run",
      [](const PyScenario& s) {
        py::gil_scoped_release release;
        return io::run_scenario(s.scenario);
      },
      py::arg("scenario"));

  // The viewer (io::view_html / write_view): overlays as (label, document text) pairs.
  auto overlays = [](const std::vector<std::pair<std::string, std::string>>& docs) {
    std::vector<io::ViewOverlay> out;
    for (const auto& [label, json] : docs) out.push_back({label, json});
    return out;
  };
  m.def(
      "_view_html",
      [overlays](const PyScenario& s, const std::vector<std::pair<std::string, std::string>>& docs) {
        const auto o = overlays(docs);
        py::gil_scoped_release release;
        return io::view_html(s.scenario, o);
      },
      py::arg("scenario"), py::arg("overlays"));
  m.def(
      "_write_view",
      [](const std::string& html, const std::string& path) {
        py::gil_scoped_release release;
        io::write_view(html, path);
      },
      py::arg("html"), py::arg("path"));
}

}  // namespace sbmpc::python
