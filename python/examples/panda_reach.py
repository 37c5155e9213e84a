"""The Franka Panda reaching a target under its joint limits.

    python python/examples/panda_reach.py PANDA.urdf [--steps N] [--dt S]

The URDF is not shipped: take it from PyPI's ``example-robot-data``
(``pip download --no-deps example-robot-data``, unzip the wheel, and pass
``cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf``).
Meshes are not read, so none need be found.

Stack: joint limits ≻ the hand's pose (position and orientation) ≻ a
posture toward the start, q̇ integrated every dt. Prints the hand's errors
every 100 steps, the median solve time, the smallest margin any joint kept
to its limits and the fastest joint speed against its limit.
"""

import argparse
import time

import numpy as np

import taskstack as ts


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("urdf", help="path to panda.urdf")
    parser.add_argument("--steps", type=int, default=800)
    parser.add_argument("--dt", type=float, default=0.01)
    parser.add_argument("--frame", default="panda_hand")
    args = parser.parse_args()

    model = ts.Model.from_urdf(args.urdf, base="fixed")
    print(f"{model.name}: {model.nq} variables {model.joint_names}")
    lower, upper, _ = model.joint_limits
    q = model.neutral()

    # A target in front of the robot and to its left, the hand pointing down.
    position = np.array([0.35, 0.45, 0.35])
    down = np.array([1.0, 0.0, 0.0, 0.0])  # [x, y, z, w]: half a turn about x

    st = ts.Stack(model)
    limits, reach, rest = st.add_level("limits"), st.add_level("reach"), st.add_level("posture")
    st.add(limits, ts.JointLimits(model))
    task = st.add(reach, ts.FrameTask(model, args.frame, position=position, orientation_xyzw=down, gain=10.0))
    st.add(rest, ts.PostureTask(model, model.neutral(), gain=1.0))

    times = []
    held = True
    margin = np.inf
    speed = 0.0
    _, _, velocity = model.joint_limits
    for step in range(args.steps + 1):
        cfg = model.configuration(q)
        if step % 100 == 0:
            e = task.error(cfg)
            print(f"step {step:4d}: position error {np.linalg.norm(e[:3]):.2e} m, orientation error {np.linalg.norm(e[3:]):.2e} rad")
        if step == args.steps:
            break
        t0 = time.perf_counter()
        sol = st.solve(cfg)
        times.append(time.perf_counter() - t0)
        q = model.integrate(q, sol.qdot, args.dt)
        held &= bool(np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9))
        margin = min(margin, float(np.min(np.minimum(q - lower, upper - q))))
        speed = max(speed, float(np.max(np.abs(sol.qdot) / velocity)))

    p, quat = model.configuration(q).frame_pose(args.frame)
    print(f"hand at {np.round(p, 4)}, quaternion {np.round(quat, 4)}")
    print(f"levels: {[(lv.name, lv.status) for lv in sol.levels]}")
    print(f"median solve {1e6 * np.median(times):.1f} µs over {len(times)} cycles")
    print(f"limits held: {held} (smallest margin {margin:.4f}, fastest joint at {100 * speed:.0f} % of its limit)")
    if not held:
        raise SystemExit("a joint left its limits")


if __name__ == "__main__":
    main()
