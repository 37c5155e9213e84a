"""The README's rows example: a velocity box above a task that asks for
more than it allows. The box wins; the task is reported 1 rad/s short.

    python python/examples/rows.py
"""

import numpy as np

import taskstack as ts

st = ts.Stack(2)  # two joint velocities
limits = st.add_level("joint limits")
st.add_rows(limits, np.eye(2), [-0.5, -0.5], [0.5, 0.5])  # |q̇ᵢ| ≤ 0.5 rad/s
task = st.add_level("task")
st.add_rows(task, [[1.0, 1.0]], [2.0], [2.0])  # q̇₀ + q̇₁ = 2 (lists work too)

sol = st.solve()
print("qdot =", sol.qdot)  # [0.5 0.5]: the box wins
for level in sol.levels:
    print(f"{level.name:>12}: {level.status}, slack {level.slack_norm:.3f}")
assert np.allclose(sol.qdot, [0.5, 0.5], atol=1e-6)
assert abs(sol.levels[1].slack_norm - 1.0) < 1e-6
