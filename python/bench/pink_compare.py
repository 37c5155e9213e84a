"""taskstack beside pink on the same Panda tasks, in the same closed loop.

    python python/bench/pink_compare.py PANDA.urdf [--steps N] [--dt S] [--runs R]

Not part of the package and not run by CI. Run it in a virtual environment
of its own that has both::

    python3 -m venv /tmp/venv-pink
    /tmp/venv-pink/bin/pip install pin-pink daqp ./python
    /tmp/venv-pink/bin/python python/bench/pink_compare.py panda.urdf

(the Panda URDF from PyPI's ``example-robot-data``, see
``python/examples/panda_reach.py``).

Both sides run the same closed loop from the same start: a pose task on
``panda_hand`` (position and orientation, gain K = 10 /s) and a posture task
toward the start (gain 1 /s) under the joint position and velocity limits,
q integrated with dt = 10 ms. taskstack: limits ≻ hand ≻ posture, solved by
``st.solve(cfg)``. pink: one weighted QP of both tasks (hand cost 1,
posture cost 1e-3, gains K·dt so that both ask for the same rates) under its
default configuration and velocity limits, solved by ``solve_ik`` with the
daqp back end. The timed call on each side is the solve alone (taskstack's
includes assembling the rows from the configuration; pink's its Jacobians
and QP set-up); the configuration updates are timed apart as the rest of
the cycle. Prints the median and 90th percentile of each, and the final
errors, side by side.
"""

import argparse
import time

import numpy as np

TARGET_POSITION = np.array([0.45, 0.25, 0.40])
TARGET_XYZW = np.array([1.0, 0.0, 0.0, 0.0])  # the hand pointing down
FRAME = "panda_hand"
GAIN = 10.0  # [1/s]
POSTURE_GAIN = 1.0  # [1/s]


def rotation_of(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def angle_between(a, b):
    return float(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1)))


def run_taskstack(urdf, steps, dt):
    import taskstack as ts

    model = ts.Model.from_urdf(urdf)
    q0 = model.neutral()
    st = ts.Stack(model)
    st.add(st.add_level("limits"), ts.JointLimits(model))
    st.add(st.add_level("hand"), ts.FrameTask(model, FRAME, position=TARGET_POSITION, orientation_xyzw=TARGET_XYZW, gain=GAIN))
    st.add(st.add_level("posture"), ts.PostureTask(model, q0, gain=POSTURE_GAIN))
    q = q0.copy()
    solve, rest = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        cfg = model.configuration(q)
        t1 = time.perf_counter()
        sol = st.solve(cfg)
        t2 = time.perf_counter()
        q = model.integrate(q, sol.qdot, dt)
        t3 = time.perf_counter()
        solve.append(t2 - t1)
        rest.append((t1 - t0) + (t3 - t2))
    p, quat = model.configuration(q).frame_pose(FRAME)
    lower, upper, _ = model.joint_limits
    inside = bool(np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9))
    return {
        "name": f"taskstack ({model.nv} velocities)",
        "solve": np.array(solve),
        "rest": np.array(rest),
        "position_error": float(np.linalg.norm(p - TARGET_POSITION)),
        "orientation_error": angle_between(rotation_of(quat), rotation_of(TARGET_XYZW)),
        "inside": inside,
        "q0": q0,
    }


def run_pink(urdf, steps, dt, q0_taskstack):
    import pinocchio as pin
    import pink
    from pink.tasks import FrameTask, PostureTask

    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    # The same start: taskstack's neutral q, the mimic finger given its leader's value.
    q0 = pin.neutral(model)
    names = list(model.names)[1:]
    ts_names = [f"panda_joint{i}" for i in range(1, 8)] + ["panda_finger_joint1"]
    for name, value in zip(ts_names, q0_taskstack):
        q0[model.joints[model.getJointId(name)].idx_q] = value
    if "panda_finger_joint2" in names:
        q0[model.joints[model.getJointId("panda_finger_joint2")].idx_q] = q0_taskstack[-1]
    configuration = pink.Configuration(model, data, q0)
    hand = FrameTask(FRAME, position_cost=1.0, orientation_cost=1.0, gain=GAIN * dt)
    hand.set_target(pin.SE3(rotation_of(TARGET_XYZW), TARGET_POSITION))
    posture = PostureTask(cost=1e-3, gain=POSTURE_GAIN * dt)
    posture.set_target(q0)
    tasks = [hand, posture]
    q = q0.copy()
    solve, rest = [], []
    for _ in range(steps):
        t1 = time.perf_counter()
        v = pink.solve_ik(configuration, tasks, dt, solver="daqp")
        t2 = time.perf_counter()
        q = configuration.integrate(v, dt)
        configuration = pink.Configuration(model, data, q)
        t3 = time.perf_counter()
        solve.append(t2 - t1)
        rest.append(t3 - t2)
    pose = configuration.get_transform_frame_to_world(FRAME)
    inside = bool(np.all(q >= model.lowerPositionLimit - 1e-9) and np.all(q <= model.upperPositionLimit + 1e-9))
    return {
        "name": f"pink + daqp ({model.nv} velocities)",
        "solve": np.array(solve),
        "rest": np.array(rest),
        "position_error": float(np.linalg.norm(pose.translation - TARGET_POSITION)),
        "orientation_error": angle_between(pose.rotation, rotation_of(TARGET_XYZW)),
        "inside": inside,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("urdf")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--dt", type=float, default=0.01)
    parser.add_argument("--runs", type=int, default=3, help="closed loops per side; the medians pool them")
    args = parser.parse_args()

    results = []
    for _ in range(args.runs):
        ours = run_taskstack(args.urdf, args.steps, args.dt)
        theirs = run_pink(args.urdf, args.steps, args.dt, ours["q0"])
        results.append((ours, theirs))

    def pooled(side, key):
        return np.concatenate([r[side][key] for r in results]) * 1e6

    rows = []
    for side in (0, 1):
        last = results[-1][side]
        solve, rest = pooled(side, "solve"), pooled(side, "rest")
        rows.append(
            (
                last["name"],
                np.median(solve),
                np.percentile(solve, 90),
                np.median(rest),
                last["position_error"],
                last["orientation_error"],
                last["inside"],
            )
        )
    print(f"{args.runs} closed loops of {args.steps} steps, dt = {args.dt} s, frame {FRAME}")
    header = f"{'':32} {'solve median':>13} {'solve p90':>10} {'rest median':>12} {'final |dp|':>11} {'final angle':>12} {'in limits':>9}"
    print(header)
    for name, med, p90, rest, dp, da, inside in rows:
        print(f"{name:32} {med:10.1f} µs {p90:7.1f} µs {rest:9.1f} µs {dp:11.2e} {da:12.2e} {str(inside):>9}")
    ratio = rows[1][1] / rows[0][1]
    print(f"pink's median solve is {ratio:.1f} times taskstack's (taskstack at {100 / ratio:.0f} % of pink's)")


if __name__ == "__main__":
    main()
