"""PythonModel: a model defined in Python plans exactly like the same model in C++."""
import math

import numpy as np
import pytest

import sbmpc
from conftest import TABLE_4_3, load_json
from test_typed import problem_of, world_of


def k2d(x, u):
    # Eq. 4.1 with the same operations as the C++ model (math.cos / math.sin: the same libm).
    return (u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[1])


def clone(**kw):
    c = sbmpc.Kinematic2D()
    return sbmpc.PythonModel(3, 2, 2, derivative=k2d, state_bounds=c.default_state_bounds(),
                             input_bounds=c.default_input_bounds(), name="k2d-python", **kw)


def test_python_model_plans_like_the_cpp_model():
    s = load_json(TABLE_4_3 / "000.json")
    cpp, py = sbmpc.Kinematic2D(), clone()
    np.testing.assert_array_equal(py.default_settings().grid_resolution, cpp.default_settings().grid_resolution)
    a = sbmpc.Planner(cpp, world_of(s)).plan(problem_of(cpp, s))
    b = sbmpc.Planner(py, world_of(s)).plan(problem_of(py, s))
    assert a.status == b.status == "success" and b.model == "k2d-python"
    assert (a.cost, a.expansions, a.nodes) == (b.cost, b.expansions, b.nodes)
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    np.testing.assert_array_equal(a.controls, b.controls)


def test_python_model_interface():
    m = clone(position_indices=[0, 1])
    assert (m.state_dim, m.input_dim, m.position_dim, m.position_indices) == (3, 2, 2, [0, 1])
    np.testing.assert_array_equal(m.derivative([0, 0, 0], [2, 0.1]), [2.0, 0.0, 0.1])
    assert (3, 2, 2) in sbmpc.PYTHON_MODEL_DIMS and (12, 5, 3) in sbmpc.PYTHON_MODEL_DIMS
    # A 3-D model whose position is not the first coordinates: [vx vy vz x y z], input = acceleration.
    acc = sbmpc.PythonModel(6, 3, 3, derivative=lambda x, u: np.concatenate([u, x[:3]]),
                            position_indices=[3, 4, 5], input_bounds=([-1] * 3, [1] * 3))
    np.testing.assert_array_equal(acc.position([1, 2, 3, 4, 5, 6]), [4, 5, 6])
    np.testing.assert_array_equal(acc.grid_resolution(0.5), [0, 0, 0, 0.5, 0.5, 0.5])
    w = sbmpc.World(3)
    w.add(sbmpc.Sphere([2.0, 0.0, 0.0], 0.5))
    p = sbmpc.Problem(start=np.zeros(6), goal_position=[4.0, 0.0, 0.0], goal_radius=0.5,
                      state_bounds=([-2] * 3 + [-10] * 3, [2] * 3 + [10] * 3), input_bounds=([-1] * 3, [1] * 3))
    r = sbmpc.Planner(acc, w, sbmpc.Settings(branching=15)).plan(p)
    assert r.status == "success"
    assert np.linalg.norm(r.trajectory[-1, 3:] - [4, 0, 0]) <= 0.5
    assert all(w.point_free(q) for q in r.trajectory[:, 3:])


def test_python_model_errors():
    ib = ([0, -1], [1, 1])
    with pytest.raises(ValueError, match=r"\(5, 2, 2\) is not a compiled combination.*\(3, 2, 2\)"):
        sbmpc.PythonModel(5, 2, 2, derivative=k2d, input_bounds=ib)
    with pytest.raises(TypeError, match="^derivative: must be callable"):
        sbmpc.PythonModel(3, 2, 2, derivative=3, input_bounds=ib)
    with pytest.raises(ValueError, match="^position_indices: index 7"):
        sbmpc.PythonModel(3, 2, 2, derivative=k2d, position_indices=[0, 7], input_bounds=ib)
    with pytest.raises(ValueError, match="^input_bounds: must be finite"):
        sbmpc.PythonModel(3, 2, 2, derivative=k2d, input_bounds=([0, -math.inf], [1, 1]))
    with pytest.raises(ValueError, match=r"^input_bounds\.min\[0\]: greater than"):
        sbmpc.PythonModel(3, 2, 2, derivative=k2d, input_bounds=([2, -1], [1, 1]))
    p = sbmpc.Problem(start=[0, 0, 0], goal_position=[5, 0], state_bounds=([-9] * 3, [9] * 3), input_bounds=ib)

    def short(x, u):
        return (1.0, 2.0)
    with pytest.raises(ValueError, match="^derivative: must return 3 numbers, got 2"):
        sbmpc.Planner(sbmpc.PythonModel(3, 2, 2, derivative=short, input_bounds=ib), sbmpc.World(2)).plan(p)

    def text(x, u):
        return "abc"
    with pytest.raises(ValueError, match="^derivative: must return a sequence of 3 numbers"):
        sbmpc.Planner(sbmpc.PythonModel(3, 2, 2, derivative=text, input_bounds=ib), sbmpc.World(2)).plan(p)

    class Boom(Exception):
        pass

    def boom(x, u):
        raise Boom("from the model")
    planner = sbmpc.Planner(sbmpc.PythonModel(3, 2, 2, derivative=boom, input_bounds=ib), sbmpc.World(2))
    with pytest.raises(Boom, match="from the model"):
        planner.plan(p)
    with pytest.raises(Boom):  # the planner is still usable (and fails the same way)
        planner.plan(p)
