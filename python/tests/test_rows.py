"""Stacks of plain rows: the README's example, bounds, weights, entries,
options and reports."""

import math

import numpy as np
import pytest

import taskstack as ts

STATUSES = {"solved", "almost_solved", "not_reached", "failed"}


def readme_stack():
    st = ts.Stack(2)
    lv = st.add_level("limits")
    st.add_rows(lv, np.eye(2), [-0.5, -0.5], [0.5, 0.5])
    task = st.add_level("task")
    st.add_rows(task, [[1.0, 1.0]], [2.0], [2.0])
    return st


def test_the_readme_example_the_box_wins_and_the_task_is_short():
    sol = readme_stack().solve()
    assert isinstance(sol.qdot, np.ndarray) and sol.qdot.dtype == np.float64
    np.testing.assert_allclose(sol.qdot, [0.5, 0.5], atol=1e-6)
    assert [lv.name for lv in sol.levels] == ["limits", "task"]
    assert sol.levels[0].slack_norm < 1e-9
    assert sol.levels[1].slack_norm == pytest.approx(1.0, abs=1e-6)
    assert all(lv.status == "solved" for lv in sol.levels)
    assert sol.levels[1].rows == 1 and sol.level("task").rows == 1
    assert sol.complete and sol.all_solved and sol.time_us > 0


def test_open_sides_as_inf_or_none_and_lists():
    st = ts.Stack(3)
    lv = st.add_level("one sided")
    st.add_rows(lv, [[1, 0, 0], [0, 1, 0]], [1.0, None], [math.inf, -2.0])
    st.add_rows(lv, [[0, 0, 1]], None, [-3.0])
    sol = st.solve()
    np.testing.assert_allclose(sol.qdot, [1.0, -2.0, -3.0], atol=1e-6)
    # A scalar bound applies to every row.
    st2 = ts.Stack(2)
    st2.add_rows(st2.add_level("box"), np.eye(2), -1.0, 1.0)
    st2.add_rows(st2.add_level("far"), np.eye(2), [5, -5], [5, -5])
    np.testing.assert_allclose(st2.solve().qdot, [1, -1], atol=1e-6)


def test_weights_shape_the_minimal_norm_step():
    st = ts.Stack(2)
    st.add_rows(st.add_level("sum"), [[1.0, 1.0]], [1.0], [1.0])
    np.testing.assert_allclose(st.solve().qdot, [0.5, 0.5], atol=1e-6)
    st.set_weights([1.0, 4.0])
    # min q0² + 4 q1² on q0 + q1 = 1: q = (0.8, 0.2).
    np.testing.assert_allclose(st.solve().qdot, [0.8, 0.2], atol=1e-6)


def test_damping_is_damped_least_squares():
    st = ts.Stack(2)
    lv = st.add_level("sum")
    st.add_rows(lv, [[1.0, 1.0]], [1.0], [1.0])
    st.set_damping(lv, 0.5)
    # q = Jᵀ (J Jᵀ + d²)⁻¹ v = (1, 1) / (2 + 0.25).
    np.testing.assert_allclose(st.solve().qdot, [1 / 2.25, 1 / 2.25], atol=1e-9)
    st.set_damping(lv, 0.0)
    np.testing.assert_allclose(st.solve().qdot, [0.5, 0.5], atol=1e-9)
    with pytest.raises(ValueError, match="damping"):
        st.set_damping(lv, -1.0)
    with pytest.raises(ValueError, match="another stack"):
        ts.Stack(2).set_damping(lv, 0.1)


def test_a_rows_entry_is_live():
    st = ts.Stack(1)
    lv = st.add_level("goal")
    entry = st.add_rows(lv, [[1.0]], [1.0], [1.0], name="goal")
    assert entry.name == "goal"
    assert st.solve().qdot[0] == pytest.approx(1.0)
    entry.set([[1.0]], [3.0], [3.0])
    assert st.solve().qdot[0] == pytest.approx(3.0)
    a, lo, hi = entry.rows
    np.testing.assert_array_equal(a, [[1.0]])
    assert (lo[0], hi[0]) == (3.0, 3.0)
    entry.enabled = False
    assert st.solve().qdot[0] == pytest.approx(0.0) and not entry.enabled
    entry.enabled = True
    other = st.add_rows(lv, [[1.0]], [0.0], [0.0], weight=3.0)
    # Weights 1 and 3 on (q − 3)² and q²: q = 3/4.
    assert st.solve().qdot[0] == pytest.approx(0.75, abs=1e-6)
    other.weight = 1.0
    assert st.solve().qdot[0] == pytest.approx(1.5, abs=1e-6)


def test_both_methods_agree_and_report_their_method():
    st = readme_stack()
    a = st.solve(method="active_set")
    b = st.solve(method="clarabel")
    np.testing.assert_allclose(a.qdot, b.qdot, atol=1e-5)
    assert {lv.method for lv in a.levels} == {"active_set"}
    assert {lv.method for lv in b.levels} == {"clarabel"}
    assert all(lv.status in STATUSES for lv in a.levels + b.levels)


def test_a_passed_deadline_leaves_levels_not_reached():
    sol = readme_stack().solve(deadline_us=0)
    assert [lv.status for lv in sol.levels] == ["not_reached", "not_reached"]
    assert not sol.complete
    np.testing.assert_array_equal(sol.qdot, [0.0, 0.0])


def test_level_handles_and_names():
    st = ts.Stack(2)
    a, b = st.add_level("a"), st.add_level("b")
    assert (a.name, a.index, b.index) == ("a", 0, 1)
    assert st.level_names == ["a", "b"] and st.n == 2 and st.model is None
    with pytest.raises(KeyError, match="no level named `c`"):
        readme_stack().solve().level("c")


def test_to_dict_matches_the_attributes():
    sol = readme_stack().solve()
    d = sol.to_dict()
    assert d["qdot"] == pytest.approx(list(sol.qdot))
    assert [lv["name"] for lv in d["levels"]] == ["limits", "task"]
    assert [lv["status"] for lv in d["levels"]] == [lv.status for lv in sol.levels]
    assert d["complete"] is True
