"""Closed loops on the committed 7-dof arm: the stack drives the robot, and
the NumPy reference kinematics (reference_fk) checks where it went."""

import numpy as np
import pytest

import taskstack as ts
from reference_fk import ReferenceArm, homogeneous, quat_xyzw, rotation_angle

DT = 0.01


@pytest.fixture
def ref(arm_path):
    return ReferenceArm(arm_path)


def goal_q(model, seed, spread=0.4):
    rng = np.random.default_rng(seed)
    lower, upper, _ = model.joint_limits
    q = model.neutral()[:7] + rng.uniform(-spread, spread, 7)
    return np.clip(q, np.where(np.isfinite(lower[:7]), lower[:7] + 0.05, -np.inf), np.where(np.isfinite(upper[:7]), upper[:7] - 0.05, np.inf))


def run(st, model, q, steps, check=None):
    for _ in range(steps):
        cfg = model.configuration(q)
        sol = st.solve(cfg)
        assert sol.all_solved
        assert {l.warm_start for l in sol.levels} <= {"cold", "held", "adjusted", "rejected"}
        q = model.integrate(q, sol.qdot, DT)
        if check is not None:
            check(q)
    return q


def test_a_pose_under_limits_and_a_live_target(arm, ref):
    lower, upper, _ = arm.joint_limits
    st = ts.Stack(arm)
    limits, tool, rest = st.add_level("limits"), st.add_level("tool"), st.add_level("posture")
    st.add(limits, ts.JointLimits(arm))
    goal = ref.poses(goal_q(arm, 1))["tool"]
    task = st.add(tool, ts.FrameTask(arm, "tool", position=goal[:3, 3], orientation_xyzw=quat_xyzw(goal[:3, :3])))
    posture = st.add(rest, ts.PostureTask(arm, arm.neutral()))
    assert task.in_stack and posture.in_stack and task.gain == 10.0

    def inside_limits(q):
        assert np.all(q[:6] >= lower[:6] - 1e-9) and np.all(q[:6] <= upper[:6] + 1e-9)

    q = run(st, arm, arm.neutral(), 600, inside_limits)
    reached = ref.poses(q)["tool"]
    assert np.linalg.norm(reached[:3, 3] - goal[:3, 3]) < 1e-5
    assert rotation_angle(reached[:3, :3], goal[:3, :3]) < 1e-4
    assert np.linalg.norm(task.error(q)) < 1e-4

    # The handle is live: a new target moves the stack's task.
    second = ref.poses(goal_q(arm, 2))["tool"]
    task.set_target(position=second[:3, 3], orientation_xyzw=quat_xyzw(second[:3, :3]))
    np.testing.assert_allclose(task.target[0], second[:3, 3])
    q = run(st, arm, q, 600, inside_limits)
    reached = ref.poses(q)["tool"]
    assert np.linalg.norm(reached[:3, 3] - second[:3, 3]) < 1e-5
    assert rotation_angle(reached[:3, :3], second[:3, :3]) < 1e-4

    # Switched off, the task no longer holds the tool: only the posture acts.
    task.enabled = False
    q_off = run(st, arm, q, 300)
    np.testing.assert_allclose(q_off, arm.neutral(), atol=0.1)
    assert np.linalg.norm(ref.position(q_off, "tool") - second[:3, 3]) > 1e-3


def test_a_target_beyond_the_limits_stops_at_them(arm, ref):
    lower, upper, _ = arm.joint_limits
    st = ts.Stack(arm)
    st.add(st.add_level("limits"), ts.JointLimits(arm))
    q_goal = arm.neutral()
    q_goal[0] = 4.0  # beyond joint1's upper limit 2.8
    st.add(st.add_level("posture"), ts.PostureTask(arm, q_goal, gain=5.0))
    q = run(st, arm, arm.neutral(), 1500)
    assert q[0] <= upper[0] and q[0] == pytest.approx(upper[0], abs=5e-3)
    # Position only: three rows, the orientation free.
    position_only = ts.FrameTask(arm, "tool", position=ref.position(q, "tool"))
    assert position_only.target[1] is None and position_only.error(q).shape == (3,)


def test_a_planar_base_and_an_arm(arm_path, ref):
    m = ts.Model.from_urdf(arm_path, base="planar", height=0.1)
    st = ts.Stack(m)
    st.add(st.add_level("limits"), ts.JointLimits(m, base_speeds=[0.8, 0.8, 1.0]))
    base = st.add(st.add_level("base"), ts.BaseTask(m, [0.5, -0.3, 0.4]))
    q_arm = goal_q(m, 4)
    c, s = np.cos(0.4), np.sin(0.4)
    world_from_root = homogeneous(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), [0.5, -0.3, 0.1])
    target = ref.poses(q_arm, world_from_root)["tool"][:3, 3]
    st.add(st.add_level("tool"), ts.FrameTask(m, "tool", position=target))
    st.add(st.add_level("posture"), ts.PostureTask(m, m.neutral(), gain=0.5))
    q = run(st, m, m.neutral(), 800)
    np.testing.assert_allclose(q[7:], [0.5, -0.3, 0.4], atol=1e-5)
    np.testing.assert_allclose(np.abs(base.error(q)), 0.0, atol=1e-5)
    reached = ref.poses(q[:7], world_from_root)["tool"][:3, 3]
    np.testing.assert_allclose(reached, target, atol=1e-5)
    np.testing.assert_allclose(m.configuration(q).frame_pose("tool")[0], reached, atol=1e-12)


def test_a_relative_pose_and_the_centre_of_mass(arm, ref):
    q_goal = goal_q(arm, 5)
    poses = ref.poses(q_goal)
    link2_from_tool = np.linalg.inv(poses["link2"]) @ poses["tool"]
    st = ts.Stack(arm)
    st.add(st.add_level("limits"), ts.JointLimits(arm))
    rel = st.add(
        st.add_level("relative"),
        ts.RelativeFrameTask(
            arm, "tool", "link2", position=link2_from_tool[:3, 3], orientation_xyzw=quat_xyzw(link2_from_tool[:3, :3])
        ),
    )
    com = st.add(st.add_level("com"), ts.ComTask(arm, ref.com(q_goal), axes="xy", gain=5.0))
    st.add(st.add_level("posture"), ts.PostureTask(arm, arm.neutral()))
    q = run(st, arm, arm.neutral(), 800)
    p = ref.poses(q)
    reached = np.linalg.inv(p["link2"]) @ p["tool"]
    np.testing.assert_allclose(reached[:3, 3], link2_from_tool[:3, 3], atol=1e-5)
    assert rotation_angle(reached[:3, :3], link2_from_tool[:3, :3]) < 1e-4
    np.testing.assert_allclose(ref.com(q)[:2], ref.com(q_goal)[:2], atol=1e-5)
    assert np.linalg.norm(rel.error(q)) < 1e-4 and np.linalg.norm(com.error(q)[:2]) < 1e-5


def test_self_collision_keeps_the_tool_off_the_base(arm, ref):
    sc = ts.SelfCollision(arm, safety_distance=0.03)
    assert set(sc.bodies) == {"base_link", "link1", "link2", "link4", "link6", "tool"}
    assert ("base_link", "tool") in sc.pairs
    assert ("base_link", "link1") in [(a, b) for a, b, _ in sc.excluded]
    # The tool is driven into the base's box; without the dampers it goes in.
    inside = [0.12, 0.0, 0.05]

    def closest_approach(with_dampers):
        st = ts.Stack(arm)
        lv = st.add_level("limits")
        st.add(lv, ts.JointLimits(arm))
        dampers = ts.SelfCollision(arm, safety_distance=0.03)
        if with_dampers:
            st.add(st.add_level("collision"), dampers)
        st.add(st.add_level("tool"), ts.FrameTask(arm, "tool", position=inside, gain=5.0))
        k = dampers.pairs.index(("base_link", "tool"))
        closest = []
        run(st, arm, arm.neutral(), 400, lambda q: closest.append(dampers.distances(q)[k]))
        return min(closest)

    assert closest_approach(False) < -0.01
    assert closest_approach(True) > 0.0


def test_self_collision_classifies_pairs_at_its_safety_distance(arm):
    def same(a, b):
        return a.pairs == b.pairs and a.excluded == b.excluded

    # By default the threshold is the safety distance, at least 2 cm.
    assert same(ts.SelfCollision(arm, safety_distance=0.05), ts.SelfCollision(arm, safety_distance=0.05, threshold=0.05))
    assert same(ts.SelfCollision(arm, safety_distance=0.01), ts.SelfCollision(arm, safety_distance=0.01, threshold=0.02))
    # A larger threshold excludes at least the pairs a smaller one does.
    wide = ts.SelfCollision(arm, safety_distance=0.03, threshold=0.3)
    narrow = ts.SelfCollision(arm, safety_distance=0.03, threshold=0.02)
    assert {(a, b) for a, b, _ in narrow.excluded} <= {(a, b) for a, b, _ in wide.excluded}


def test_world_collision_keeps_the_arm_off_a_block_its_tool_is_sent_into(arm, ref):
    # A 10 cm block around a goal of the tool's, clear of the arm at the
    # start (a start inside it is pushed out, not kept out).
    goal = ref.poses(goal_q(arm, 5))["tool"][:3, 3]
    half = np.array([0.05, 0.05, 0.05])

    def inside_block(p):
        return bool(np.all(np.abs(p - goal) < half))

    def approach(with_dampers):
        st = ts.Stack(arm)
        st.add(st.add_level("limits"), ts.JointLimits(arm))
        dampers = ts.WorldCollision(arm, safety_distance=0.02)
        dampers.set_boxes([(goal, half)])
        if with_dampers:
            st.add(st.add_level("collision"), dampers)
        st.add(st.add_level("tool"), ts.FrameTask(arm, "tool", position=goal, gain=5.0))
        seen = {"inside": False, "nearest": np.inf}

        def check(q):
            seen["inside"] |= inside_block(ref.poses(q)["tool"][:3, 3])
            if with_dampers:
                body, box, d = dampers.nearest
                assert box == 0 and body in dampers.bodies
                seen["nearest"] = min(seen["nearest"], d)

        run(st, arm, arm.neutral(), 500, check)
        return seen

    free = approach(False)
    assert free["inside"], "the tool task alone does not reach into the block"
    held = approach(True)
    assert not held["inside"] and held["nearest"] > 0.0, held
    # It comes to the safety distance, at the dampers' pace.
    assert held["nearest"] < 0.03, held


def test_world_collision_rejects_bad_boxes_and_names(arm):
    wc = ts.WorldCollision(arm)
    assert wc.nearest is None and "tool" in wc.bodies
    wc.set_boxes([([0.5, 0.0, 0.2], [0.1, 0.1, 0.1]), ([0.0, 0.5, 0.2], [0.1, 0.2, 0.1], [0.0, 0.0, 0.0, 1.0])])
    for boxes, message in [
        ([([0.5, 0.0, np.nan], [0.1, 0.1, 0.1])], "boxes[0] centre"),
        ([([0.5, 0.0, 0.2], [0.1, 0.1])], "boxes[0] half_extents"),
        ([([0.5, 0.0, 0.2],)], "boxes[0]"),
        ([([0.5, 0.0, 0.2], [0.1, 0.1, 0.1]), ([0.5, 0.0, 0.2], [0.1, 0.1, 0.1], [0, 0, 0, 0])], "boxes[1] quat_xyzw"),
        ([([0.5, 0.0, 0.2], [-0.1, 0.1, 0.1])], "boxes[0]"),
        (3, "boxes"),
    ]:
        with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
            wc.set_boxes(boxes)
    with pytest.raises(ValueError, match="no body `gripper`"):
        wc.set_ignored(["tool", "gripper"])
    wc.set_ignored(["tool"])
    for gain, safety in [(0.0, 0.02), (np.nan, 0.02), (0.5, -0.1)]:
        with pytest.raises(ValueError):
            ts.WorldCollision(arm, gain, safety)
    with pytest.raises(ValueError, match="base_speeds"):
        ts.WorldCollision(arm, base_speeds=[1.0, 1.0])


def test_links_given_as_meshes_are_named_or_given_stand_ins(arm_path):
    # link3 and link5 (no collision primitive in the fixture) given as meshes.
    text = arm_path.read_text()
    mesh = '<collision><geometry><mesh filename="part.stl"/></geometry></collision>'
    for link in ("link3", "link5"):
        assert f'<link name="{link}">' in text
        text = text.replace(f'<link name="{link}">', f'<link name="{link}">{mesh}', 1)
    model = ts.Model.from_urdf_string(text)
    plain = ts.SelfCollision(model, safety_distance=0.03)
    assert plain.without_bodies == ["link3", "link5"]
    assert not any(b.startswith(("link3", "link5")) for b in plain.bodies)
    # With stand-ins, each reaches its child with a capsule on it; what is
    # left bare (no child off its origin) is named.
    with_stand_ins = ts.SelfCollision(model, safety_distance=0.03, stand_in_radius=0.04)
    stand_ins = [b for b in with_stand_ins.bodies if "~" in b]
    assert stand_ins and all(b.split("~")[0] in ("link3", "link5") for b in stand_ins)
    covered = {b.split("~")[0] for b in stand_ins}
    assert set(with_stand_ins.without_bodies) == {"link3", "link5"} - covered
    with pytest.raises(ValueError, match="stand_in_radius"):
        ts.SelfCollision(model, stand_in_radius=float("nan"))
    with pytest.raises(ValueError, match="stand-in radius"):
        ts.SelfCollision(model, stand_in_radius=-0.04)
