"""solve_problem returns json.loads of what the solve_stack example prints
for the same file (timing fields apart: wall times differ run to run)."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

import taskstack as ts
from conftest import REPO

TWO_LEVELS = REPO / "examples" / "data" / "two_levels.json"


def solve_stack(path, *args):
    """The Rust example's output for ``path``, parsed."""
    out = subprocess.run(
        ["cargo", "run", "--release", "--quiet", "--example", "solve_stack", "--", str(path), *args],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def without_times(d):
    d = dict(d)
    d.pop("time_us")
    d["levels"] = [{k: v for k, v in lv.items() if k != "time_us"} for lv in d["levels"]]
    return d


def assert_same(ours, theirs):
    assert set(ours) == set(theirs)
    assert [set(lv) for lv in ours["levels"]] == [set(lv) for lv in theirs["levels"]]
    assert isinstance(ours["time_us"], float) and all(isinstance(lv["time_us"], float) for lv in ours["levels"])
    assert without_times(ours) == without_times(theirs)


@pytest.fixture(scope="module")
def dumped(tmp_path_factory):
    """A problem dumped from the arm's stack in a control cycle."""
    arm = ts.Model.from_urdf(pathlib.Path(__file__).parent / "data" / "arm7.urdf")
    st = ts.Stack(arm)
    st.add(st.add_level("limits"), ts.JointLimits(arm))
    st.add(st.add_level("tool"), ts.FrameTask(arm, "tool", position=[0.3, 0.2, 0.6], orientation_xyzw=[1, 0, 0, 0]))
    st.add(st.add_level("posture"), ts.PostureTask(arm, np.zeros(7)))
    q = arm.neutral() + 0.2
    path = tmp_path_factory.mktemp("problem") / "arm.json"
    path.write_text(st.problem_json(q))
    return path, st.solve(q)


def test_the_shipped_example_problem():
    assert_same(ts.solve_problem(TWO_LEVELS.read_text()), solve_stack(TWO_LEVELS))


def test_a_problem_dumped_from_a_robot_stack(dumped):
    path, solution = dumped
    ours = ts.solve_problem(path.read_text())
    assert_same(ours, solve_stack(path))
    # The stack's own solve is the same answer.
    assert without_times(ours) == without_times(solution.to_dict())
    np.testing.assert_array_equal(ours["qdot"], solution.qdot)


def test_the_clarabel_cascade_and_a_deadline(dumped):
    path, _ = dumped
    text = path.read_text()
    assert_same(ts.solve_problem(text, method="clarabel"), solve_stack(path, "--method", "clarabel"))
    late = ts.solve_problem(text, deadline_us=0)
    assert {lv["status"] for lv in late["levels"]} == {"not_reached"}
    assert late["complete"] is False
