"""Bad input: each mistake is the right Python exception carrying the Rust
message, never a crash."""

import math

import numpy as np
import pytest

import taskstack as ts


def two_levels():
    st = ts.Stack(2)
    return st, st.add_level("limits")


def test_stack_size():
    with pytest.raises(ValueError, match="must be at least 1"):
        ts.Stack(0)
    with pytest.raises(TypeError, match="number of variables or a Model"):
        ts.Stack("seven")


@pytest.mark.parametrize(
    "a, lo, hi, message",
    [
        ([1.0, 0.0], [0.0], [1.0], r"A: expected shape \(m, 2\), got \(2,\)"),
        (np.ones((1, 3)), [0.0], [1.0], r"A: expected shape \(m, 2\), got \(1, 3\)"),
        ([[1.0, 0.0]], [0.0, 1.0], [1.0], r"lo: expected shape \(1,\), got \(2,\)"),
        ([[1.0, 0.0]], [0.0], np.ones((1, 1)), r"hi: expected shape \(1,\), got \(1, 1\)"),
        ([[1.0, math.nan]], [0.0], [1.0], "A: entry 1 is NaN"),
        ([[1.0, 0.0]], [math.nan], [1.0], "lo: entry 0 is NaN"),
        ([[1.0, 0.0]], ["x"], [1.0], "lo: `x` is not a number or None"),
        ([[1.0, "a"]], [0.0], [1.0], "A: not an array of numbers"),
        ([[1.0, 0.0], [1.0]], [0.0, 0.0], [1.0, 1.0], "A: not an array of numbers"),
        ([[1.0, 0.0]], [2.0], [1.0], "level `limits`, row 0: lower bound 2 exceeds upper bound 1"),
        ([[1.0, 0.0]], [math.inf], [math.inf], "lower bound is \\+inf"),
    ],
)
def test_bad_rows_are_value_errors(a, lo, hi, message):
    st, lv = two_levels()
    with pytest.raises(ValueError, match=message):
        st.add_rows(lv, a, lo, hi)
    # Nothing was added.
    assert st.solve().levels[0].rows == 0


def test_levels_of_another_stack_and_bad_weights():
    st, _ = two_levels()
    other, lv = two_levels()
    with pytest.raises(ValueError, match="belongs to another stack"):
        st.add_rows(lv, np.eye(2), -1, 1)
    with pytest.raises(ValueError, match=r"w: expected shape \(2,\), got \(3,\)"):
        st.set_weights([1, 1, 1])
    with pytest.raises(ValueError, match=r"invalid parameter `weights\[0\]`: must be finite and positive"):
        st.set_weights([-1, 1])
    entry = other.add_rows(lv, np.eye(2), -1, 1)
    with pytest.raises(ValueError, match="invalid parameter `weight`"):
        entry.weight = 0.0


def test_solve_options():
    st, lv = two_levels()
    with pytest.raises(ValueError, match="method: `fast` is not one of active_set, clarabel"):
        st.solve(method="fast")
    with pytest.raises(ValueError, match="deadline_us"):
        st.solve(deadline_us=-1)
    with pytest.raises(ValueError, match="delta"):
        st.solve(delta=math.nan)
    with pytest.raises(ValueError, match="takes no configuration"):
        st.solve(np.zeros(2))


def test_bad_json_problems():
    with pytest.raises(ValueError, match="malformed problem"):
        ts.solve_problem("{")
    with pytest.raises(ValueError, match="must be at least 1"):
        ts.solve_problem('{"n": 0, "levels": []}')
    with pytest.raises(ValueError, match="level `task`, row 0: has 1 coefficients, expected n = 2"):
        ts.solve_problem('{"n": 2, "levels": [{"name": "task", "rows": [{"a": [1], "lo": 0, "hi": 0}]}]}')


def test_files_and_urdf(tmp_path, arm_path):
    missing = tmp_path / "missing.urdf"
    with pytest.raises(FileNotFoundError, match="missing.urdf: No such file"):
        ts.Model.from_urdf(missing)
    with pytest.raises(OSError):
        ts.Model.from_urdf(tmp_path)  # a directory
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="URDF could not be read"):
        ts.Model.from_urdf(bad)
    with pytest.raises(ValueError, match="`wheels` is not one of fixed, planar, diff, floating"):
        ts.Model.from_urdf(arm_path, base="wheels")
    with pytest.raises(ValueError, match="only a planar or diff base has a height"):
        ts.Model.from_urdf(arm_path, base="fixed", height=0.3)
    two_roots = "<robot name='r'><link name='a'/><link name='b'/></robot>"
    with pytest.raises(ValueError, match="invalid URDF"):
        ts.Model.from_urdf_string(two_roots)
    misspelt = (
        "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
        "<parent link='a'/><child link='b'/><limit lower='-1' uper='1' velocity='1'/></joint></robot>"
    )
    with pytest.raises(ValueError, match="joint `j`: `uper` is not an attribute of `<limit>`: a misspelling of `upper`"):
        ts.Model.from_urdf_string(misspelt)


def test_configurations(arm):
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\), got \(3,\)"):
        arm.configuration([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q: entry 2 is NaN, expected a finite number"):
        arm.configuration([0, 0, math.nan, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="expected a 1-D array"):
        arm.configuration(np.zeros((7, 1)))
    with pytest.raises(ValueError, match="dt"):
        arm.integrate(arm.neutral(), np.zeros(7), -1.0)
    with pytest.raises(ValueError, match=r"qdot: expected shape \(7,\)"):
        arm.integrate(arm.neutral(), np.zeros(6), 0.1)
    cfg = arm.configuration(arm.neutral())
    with pytest.raises(KeyError, match="unknown frame `tol`; available: tool"):
        cfg.frame_pose("tol")
    with pytest.raises(ValueError, match="expressed_in"):
        cfg.jacobian("tool", "sideways")


def test_entries(arm, arm_path):
    p = np.array([0.4, 0.0, 0.5])
    with pytest.raises(KeyError, match="unknown frame `hand`"):
        ts.FrameTask(arm, "hand", position=p)
    with pytest.raises(ValueError, match=r"position: expected shape \(3,\), got \(2,\)"):
        ts.FrameTask(arm, "tool", position=[0.4, 0.0])
    with pytest.raises(ValueError, match="must not be zero"):
        ts.FrameTask(arm, "tool", orientation_xyzw=[0, 0, 0, 0])
    with pytest.raises(ValueError, match="give position=, orientation_xyzw= or both"):
        ts.FrameTask(arm, "tool")
    with pytest.raises(ValueError, match="gain: must be finite and ≥ 0"):
        ts.FrameTask(arm, "tool", position=p, gain=-1.0)
    task = ts.FrameTask(arm, "tool", position=p)
    with pytest.raises(ValueError, match="position: entry 0 is NaN"):
        task.set_target(position=[math.nan, 0, 0])
    with pytest.raises(ValueError, match="keeps no orientation rows"):
        task.set_target(orientation_xyzw=[0, 0, 0, 1])
    with pytest.raises(ValueError, match=r"q0: expected shape \(7,\), got \(3,\)"):
        ts.PostureTask(arm, [0.0, 0.0, 0.0])
    with pytest.raises(KeyError, match="unknown joint `joint9`"):
        ts.PostureTask(arm, [0.0], joints=["joint9"])
    with pytest.raises(ValueError, match="the base task needs a planar base"):
        ts.BaseTask(arm, [0, 0, 0])
    massless = ts.Model.from_urdf_string(
        "<robot name='m'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
        "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
        "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>"
    )
    with pytest.raises(ValueError, match="has no link with a mass"):
        ts.ComTask(massless, [0, 0, 0])
    with pytest.raises(ValueError, match="axes"):
        ts.ComTask(arm, [0, 0, 0], axes="xw")
    with pytest.raises(ValueError, match="invalid parameter `gain`"):
        ts.JointLimits(arm, gain=0.0)
    with pytest.raises(KeyError, match="unknown frame `nowhere`"):
        ts.RelativeFrameTask(arm, "tool", "nowhere", position=p)


def test_stacks_of_entries(arm, arm_path):
    other = ts.Model.from_urdf(arm_path)
    st = ts.Stack(arm)
    lv = st.add_level("tasks")
    task = st.add(lv, ts.FrameTask(arm, "tool", position=[0.4, 0.0, 0.5]))
    with pytest.raises(ValueError, match="is already in a stack"):
        st.add(lv, task)
    with pytest.raises(ValueError, match="built for another model"):
        st.add(lv, ts.JointLimits(other))
    with pytest.raises(TypeError, match="Stack.add takes a task or constraint"):
        st.add(lv, np.eye(7))
    rows = ts.Stack(7)
    with pytest.raises(ValueError, match="tasks and constraints need Stack\\(model\\)"):
        rows.add(rows.add_level("l"), ts.JointLimits(arm))
    with pytest.raises(ValueError, match="needs its configuration"):
        st.solve()
    with pytest.raises(ValueError, match="of another model"):
        st.solve(other.configuration(other.neutral()))
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\)"):
        st.solve(np.zeros(3))
    with pytest.raises(ValueError, match="weight: must be finite and positive"):
        st.add(lv, ts.PostureTask(arm, arm.neutral()), weight=-2.0)
