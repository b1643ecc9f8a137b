"""Shared fixtures of the Python tests: the data folder and the sbmpc CLI (from CTest)."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

DATA = pathlib.Path(os.environ.get("SBMPC_DATA_DIR", pathlib.Path(__file__).resolve().parents[1] / "data"))
TABLE_4_3 = DATA / "scenarios" / "table-4.3"
LOOP_2D = DATA / "scenarios" / "loop-2d"


@pytest.fixture(scope="session")
def cli():
    """Run the built `sbmpc` command line (path from the SBMPC_CLI environment variable)."""
    exe = os.environ.get("SBMPC_CLI")
    if not exe:
        pytest.skip("SBMPC_CLI not set (CTest sets it to the built sbmpc)")

    def run(*args, check=True):
        p = subprocess.run([exe, "-q", *map(str, args)], capture_output=True, text=True)
        if check and p.returncode not in (0, 1):
            raise AssertionError(f"sbmpc {args} exited {p.returncode}: {p.stderr}")
        return p

    return run


def kinematic2d_derivative(x, u):
    """Eq. 4.1 written here: x' = v cos(psi), y' = v sin(psi), psi' = w."""
    return np.array([u[0] * np.cos(x[2]), u[0] * np.sin(x[2]), u[1]])


def euler_replay(start, inputs, durations, dt, f):
    """Forward Euler from `start` under piecewise-constant inputs: the states after every step."""
    x = np.array(start, dtype=float)
    states = [x.copy()]
    for u, d in zip(inputs, durations):
        for _ in range(int(round(d / dt))):
            x = x + dt * f(x, u)
            states.append(x.copy())
    return np.array(states)


def load_json(path):
    with open(path) as f:
        return json.load(f)
