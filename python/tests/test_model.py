"""The model and its configurations, checked against the NumPy forward
kinematics of reference_fk."""

import pathlib

import numpy as np
import pytest

import taskstack as ts
from reference_fk import ReferenceArm, quat_xyzw, rotation_of

JOINTS = [f"joint{i}" for i in range(1, 8)]


def random_q(model, rng):
    lower, upper, _ = model.joint_limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return rng.uniform(lower, upper)


def test_names_sizes_and_neutral(arm):
    assert arm.name == "arm7" and arm.base == "fixed"
    assert arm.joint_names == JOINTS and arm.nq == arm.nv == 7
    assert arm.frame_names[0] == "base_link" and "tool" in arm.frame_names
    lower, upper, velocity = arm.joint_limits
    assert lower[3] == -3.0 and upper[3] == -0.07 and velocity[4] == 2.6
    assert np.isinf(lower[6]) and np.isinf(upper[6])  # continuous
    q0 = arm.neutral()
    np.testing.assert_allclose(q0[:6], 0.5 * (lower[:6] + upper[:6]))
    assert q0[6] == 0.0
    assert arm.total_mass == pytest.approx(16.5)


@pytest.mark.parametrize(
    "base, extra",
    [
        ("planar", ["base_x", "base_y", "base_yaw"]),
        ("diff", ["base_x", "base_y", "base_yaw"]),
        ("floating", ["base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"]),
    ],
)
def test_mobile_bases_append_their_variables(arm_path, base, extra):
    m = ts.Model.from_urdf(arm_path, base=base)
    assert m.joint_names == JOINTS + extra and m.base == base
    q0 = m.neutral()
    assert len(q0) == m.nq and (m.nv == m.nq or base == "floating")
    if base == "floating":
        assert m.nv == 13 and q0[-1] == 1.0 and m.velocity_names[-1] == "base_wz"


def test_a_planar_base_moves_every_frame(arm_path, arm):
    m = ts.Model.from_urdf(arm_path, base="planar", height=0.25)
    q = np.concatenate([arm.neutral(), [1.0, -2.0, 0.5]])
    p, _ = m.configuration(q).frame_pose("tool")
    p_fixed, _ = arm.configuration(arm.neutral()).frame_pose("tool")
    c, s = np.cos(0.5), np.sin(0.5)
    expected = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ p_fixed + [1.0, -2.0, 0.25]
    np.testing.assert_allclose(p, expected, atol=1e-12)


def test_integrate_returns_a_new_array(arm_path, arm):
    q = arm.neutral()
    qdot = np.arange(7.0)
    q1 = arm.integrate(q, qdot, 0.1)
    np.testing.assert_allclose(q1, q + 0.1 * qdot)
    np.testing.assert_array_equal(q, arm.neutral())  # unchanged
    floating = ts.Model.from_urdf(arm_path, base="floating")
    qf = floating.neutral()
    v = np.zeros(13)
    v[7:10] = [1.0, 0.0, 0.0]
    v[10:13] = [0.0, 0.0, np.pi]  # a half turn about z in one second
    qf1 = floating.integrate(qf, v, 1.0)
    np.testing.assert_allclose(qf1[7:10], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(np.abs(qf1[10:]), [0, 0, 1, 0], atol=1e-12)
    assert np.linalg.norm(qf1[10:]) == pytest.approx(1.0)


def test_frame_poses_match_the_reference_kinematics(arm, arm_path):
    ref = ReferenceArm(arm_path)
    assert ref.variables == JOINTS
    rng = np.random.default_rng(7)
    for _ in range(25):
        q = random_q(arm, rng)
        cfg = arm.configuration(q)
        poses = ref.poses(q)
        for link in arm.frame_names:
            p, quat = cfg.frame_pose(link)
            assert p.shape == (3,) and quat.shape == (4,) and quat[3] >= 0
            np.testing.assert_allclose(p, poses[link][:3, 3], atol=1e-12)
            np.testing.assert_allclose(rotation_of(quat), poses[link][:3, :3], atol=1e-12)
            np.testing.assert_allclose(np.abs(quat), np.abs(quat_xyzw(poses[link][:3, :3])), atol=1e-9)
            np.testing.assert_allclose(cfg.frame_transform(link), poses[link], atol=1e-12)
        np.testing.assert_allclose(cfg.com(), ref.com(q), atol=1e-12)
        np.testing.assert_array_equal(cfg.q, q)


def test_jacobians_match_finite_differences_of_the_reference(arm, arm_path):
    ref = ReferenceArm(arm_path)
    rng = np.random.default_rng(3)
    q = random_q(arm, rng)
    j = arm.configuration(q).jacobian("tool")
    assert j.shape == (6, 7)
    h = 1e-6
    for k in range(7):
        dq = np.zeros(7)
        dq[k] = h
        a, b = ref.poses(q + dq)["tool"], ref.poses(q - dq)["tool"]
        np.testing.assert_allclose(j[:3, k], (a[:3, 3] - b[:3, 3]) / (2 * h), atol=1e-7)
        # ω from the rotation's derivative: S(ω) = Ṙ Rᵀ.
        r_dot = (a[:3, :3] - b[:3, :3]) / (2 * h)
        s = r_dot @ ref.poses(q)["tool"][:3, :3].T
        np.testing.assert_allclose(j[3:, k], [s[2, 1], s[0, 2], s[1, 0]], atol=1e-7)
    local = arm.configuration(q).jacobian("tool", "local")
    r = ref.poses(q)["tool"][:3, :3]
    np.testing.assert_allclose(local[:3], r.T @ j[:3], atol=1e-12)


def test_update_recomputes_in_place(arm, arm_path):
    ref = ReferenceArm(arm_path)
    cfg = arm.configuration(arm.neutral())
    q = arm.neutral() + 0.1
    cfg.update(q)
    np.testing.assert_allclose(cfg.frame_pose("tool")[0], ref.position(q, "tool"), atol=1e-12)
    assert cfg.model.name == "arm7"


def test_mimic_limits_narrow_the_leader_unless_turned_off():
    repo = pathlib.Path(__file__).resolve().parents[2]
    text = (repo / "tests" / "fixtures" / "mimic_gripper.urdf").read_text()
    lower, upper, speed = ts.Model.from_urdf_string(text).joint_limits
    assert (lower[6], upper[6], speed[6]) == (0.0, 0.035, 0.1)
    # The right finger given its leader's range: with multiplier -1 it
    # would leave the leader the single value 0.
    right = '<limit lower="-0.035" upper="0.0" effort="20" velocity="0.1"/>'
    assert right in text
    bad = text.replace(right, '<limit lower="0.0" upper="0.04" effort="20" velocity="0.1"/>')
    with pytest.raises(ValueError, match="finger_right_joint.*mimic_limits"):
        ts.Model.from_urdf_string(bad)
    own = ts.Model.from_urdf_string(bad, mimic_limits=False)
    lower, upper, speed = own.joint_limits
    assert (own.nq, lower[6], upper[6], speed[6]) == (7, 0.0, 0.04, 0.2)
