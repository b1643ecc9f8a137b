"""sbmpc: Sampling-Based Model Predictive Control (SBMPO, Caldwell 2011) from Python.

File level (the scenario format of docs/scenario-format.md, as the ``sbmpc``
command line uses it)::

    import sbmpc
    result = sbmpc.plan("tests/data/scenarios/table-4.3/000.json")   # or a dict
    result.status, result.cost, result.trajectory                     # numpy arrays
    sbmpc.simulate(scenario, result)                                  # open-loop replay
    sbmpc.run("tests/data/scenarios/loop-2d/000.json")                # closed loop

Typed level: the models (Kinematic2D, Kinematic3D, NpsAuv2Decoupled,
NpsAuv2Full, PythonModel), World and its obstacles, Settings, Problem,
Planner (plan / on_world_changed / replan) and Controller (step).
Planning, simulating and running release the GIL.
"""

import json as _json
import os as _os
import warnings as _warnings

from ._sbmpc import (  # noqa: F401  (re-exported)
    PYTHON_MODEL_DIMS,
    Box,
    Command,
    Controller,
    ControllerOptions,
    Controls,
    Heightmap,
    KnownObstacle,
    Kinematic2D,
    Kinematic3D,
    NpsAuv2Decoupled,
    NpsAuv2Full,
    NpsInputSampling,
    Planner,
    Polygon,
    Problem,
    ProblemError,
    PythonModel,
    Result,
    Run,
    Scenario,
    ScenarioError,
    Settings,
    Sphere,
    World,
    default_problem,
    load_result,
)
from . import _sbmpc

__all__ = [
    "PYTHON_MODEL_DIMS", "Box", "Command", "Controller", "ControllerOptions", "Controls", "Heightmap",
    "KnownObstacle", "Kinematic2D", "Kinematic3D", "NpsAuv2Decoupled", "NpsAuv2Full", "NpsInputSampling",
    "Planner", "Polygon", "Problem", "ProblemError", "PythonModel", "Result", "Run", "Scenario",
    "ScenarioError", "ScenarioWarning", "Settings", "Sphere", "World", "default_problem", "load_result",
    "load_scenario", "plan", "simulate", "run", "view", "View",
]


class ScenarioWarning(UserWarning):
    """An unknown field in a scenario or controls document (ignored; strict=True makes it an error)."""


def _to_json(document):
    """json.dumps with numpy arrays and numbers as lists and floats."""

    def default(o):
        if hasattr(o, "tolist"):
            return o.tolist()
        raise TypeError(f"{type(o).__name__} is not JSON serializable")

    return _json.dumps(document, default=default)


def load_scenario(scenario, strict=False):
    """Parse and validate a scenario (sbmpc-scenario/1) once.

    scenario: a path (str or os.PathLike) to a scenario file, a dict in the
        scenario format (serialised to JSON and read by the library's own
        parser, so errors are the same as the command line's), or a Scenario
        (returned as is).
    strict: unknown fields are errors instead of ScenarioWarning warnings.

    Returns a Scenario. Raises ScenarioError (a ValueError) whose message
    starts with the offending field, e.g. "goal.radius: must be >= 0, got -1".
    A file's missing `name` becomes its stem, as with `sbmpc plan`.
    """
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        s = _sbmpc._parse_scenario(_to_json(scenario), strict)
    elif isinstance(scenario, (str, _os.PathLike)):
        s = _sbmpc._load_scenario(_os.fspath(scenario), strict)
    else:
        raise TypeError(f"scenario: expected a path, a dict or a Scenario, got {type(scenario).__name__}")
    for message in s.warnings:
        _warnings.warn(message, ScenarioWarning, stacklevel=3)
    return s


def plan(scenario, strict=False):
    """Plan a scenario with SBMPO, as `sbmpc plan SCENARIO` does.

    scenario: a path, a dict in the scenario format, or a Scenario
        (see load_scenario).
    strict: unknown fields are errors instead of warnings.

    Returns a Result: .status ("success", "no_path", "limit_reached"),
    .cost, .path_length, .planning_time_s, .expansions, .nodes, .refinements,
    .trajectory (numpy, one row per integration step: the state), .times,
    .controls (numpy, one row per control: the input), .control_times,
    .control_durations, and .to_dict() -- exactly the sbmpc-result/1
    document the command line writes for the same file.

    Raises ScenarioError naming the field for an invalid scenario. The GIL
    is released while planning, so threads plan in parallel.
    """
    return _sbmpc._plan(load_scenario(scenario, strict))


def _controls(controls, scenario, strict):
    if isinstance(controls, Controls):
        return controls
    if isinstance(controls, Result):
        return _sbmpc._controls_of(controls)
    if isinstance(controls, dict):
        return _sbmpc._parse_controls(_to_json(controls), scenario, strict)
    if isinstance(controls, (str, _os.PathLike)):
        return _sbmpc._load_controls(_os.fspath(controls), scenario, strict)
    raise TypeError(f"controls: expected a Result, a dict or a path, got {type(controls).__name__}")


def simulate(scenario, controls, strict=False):
    """Replay a control sequence open loop, as `sbmpc simulate SCENARIO --controls FILE` does.

    scenario: a path, a dict or a Scenario.
    controls: a Result (e.g. from plan()), a dict with `controls`,
        `integrator` and `integration_step` (e.g. a result document), or a
        path to such a file.

    Integrates the controls from the scenario's start through its model and
    checks, in time order, the start, the input bounds, the state bounds and
    every swept segment. Returns a Result with status "simulated", the whole
    trajectory, .violation (None or {"t", "kind"}) and .goal_reached.
    Raises ScenarioError naming the field for invalid input.
    """
    s = load_scenario(scenario, strict)
    return _sbmpc._simulate(s, _controls(controls, s, strict))


def run(scenario, strict=False):
    """Run a scenario's closed loop, as `sbmpc run SCENARIO` does (section 7 of the format).

    The scenario needs `loop.max_time`. Returns a Run: .status
    ("goal_reached", "collision", "state_bounds", "timeout", "stuck"),
    .to_dict() (the sbmpc-run/1 document), .trajectory / .times (numpy, the
    plant's states), .controls / .control_durations (applied inputs).
    Raises ScenarioError naming the field when the scenario cannot run.
    """
    return _sbmpc._run(load_scenario(scenario, strict))


class View:
    """A viewer page (what `sbmpc view` writes): .html (the whole self-contained
    page), .path (where it was written, or None). In Jupyter it displays inline
    (an iframe holding the page) when it is a cell's value."""

    def __init__(self, html, path=None):
        self.html = html
        self.path = path

    def _repr_html_(self):
        import html as _html

        return ('<iframe style="width:100%;height:600px;border:0" srcdoc="'
                + _html.escape(self.html, quote=True) + '"></iframe>')

    def __repr__(self):
        where = f", written to {self.path!r}" if self.path else ""
        return f"View({len(self.html)} bytes{where})"


def _overlay(document, k):
    """(label, document text) for view(): a Result, a Run, a dict or a path."""
    if isinstance(document, (Result, Run)):
        return (f"{document.status} {k + 1}", document.to_json())
    if isinstance(document, dict):
        return (str(document.get("scenario", f"document {k + 1}")), _to_json(document))
    if isinstance(document, (str, _os.PathLike)):
        path = _os.fspath(document)
        try:
            with open(path, encoding="utf-8") as f:
                return (path, f.read())
        except OSError as e:
            raise ScenarioError(f"{path}: cannot open file ({e.strerror})") from None
    raise TypeError(f"overlays[{k}]: expected a Result, a Run, a dict or a path, got {type(document).__name__}")


def view(scenario, *overlays, out=None, labels=None, strict=False):
    """The interactive 3-D viewer page, as `sbmpc view SCENARIO [RESULT_OR_RUN ...] -o OUT` writes it.

    scenario: a path, a dict or a Scenario (see load_scenario).
    overlays: results or closed-loop runs to draw, each a Result (from plan()
        or simulate()), a Run (from run()), a dict (a sbmpc-result/1 or
        sbmpc-run/1 document) or a path to such a file. Each gets its own colour
        and a legend entry labelled with `labels[k]` when given, else the path
        for files (as the command line labels them) or the status for objects.
    out: when given, the page is also written there atomically (no partial file).

    Returns a View (.html, .path) that displays inline in Jupyter. Raises
    ScenarioError "<label>: <field>: <reason>" for an overlay that is not a
    result or run of the scenario's model (nothing is written then).
    """
    s = load_scenario(scenario, strict)
    docs = [_overlay(d, k) for k, d in enumerate(overlays)]
    if labels is not None:
        labels = list(labels)
        if len(labels) != len(docs):
            raise ValueError(f"labels: expected {len(docs)} labels (one per overlay), got {len(labels)}")
        docs = [(str(label), text) for label, (_, text) in zip(labels, docs)]
    html = _sbmpc._view_html(s, docs)
    if out is not None:
        _sbmpc._write_view(html, _os.fspath(out))
    return View(html, _os.fspath(out) if out is not None else None)
