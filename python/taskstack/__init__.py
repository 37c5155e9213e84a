"""taskstack: strictly prioritised (hierarchical) velocity-level robot control.

Rows ``lo <= A @ qdot <= hi`` (tasks, constraints, plain rows) are placed in
priority levels of a :class:`Stack`; ``Stack.solve`` returns the joint
velocities that satisfy each level as well as possible without degrading
any level above it. See ``python/README.md`` for a tour.
"""

from ._taskstack import (
    BaseTask,
    ComTask,
    Configuration,
    FrameTask,
    JointLimits,
    Level,
    LevelReport,
    Model,
    PostureTask,
    RelativeFrameTask,
    RowsEntry,
    SelfCollision,
    Solution,
    Stack,
    WorldCollision,
    __version__,
    solve_problem,
)

__all__ = [
    "BaseTask",
    "ComTask",
    "Configuration",
    "FrameTask",
    "JointLimits",
    "Level",
    "LevelReport",
    "Model",
    "PostureTask",
    "RelativeFrameTask",
    "RowsEntry",
    "SelfCollision",
    "Solution",
    "Stack",
    "WorldCollision",
    "__version__",
    "solve_problem",
]
