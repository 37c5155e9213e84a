"""Type stubs of taskstack: strictly prioritised (hierarchical) velocity-level
robot control. Units: metres, radians, seconds; quaternions ``[x, y, z, w]``.
"""

from collections.abc import Sequence
from os import PathLike
from typing import Any, Literal, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
Bounds = Union[npt.ArrayLike, Sequence[Optional[float]], float, None]
"""Row bounds: numbers, ``±inf`` or ``None`` for an open side."""
Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]
Pose = tuple[Vector, Vector]
"""``(position (3,) [m], quaternion_xyzw (4,))``."""
BaseKind = Literal["fixed", "planar", "diff", "differential", "omni", "floating"]
MethodName = Literal["active_set", "active-set", "clarabel"]
Status = Literal["solved", "almost_solved", "not_reached", "failed"]
Entry = Union[
    "FrameTask", "RelativeFrameTask", "BaseTask", "PostureTask", "ComTask", "JointLimits", "SelfCollision",
    "WorldCollision",
]

class Model:
    """A robot read from a URDF on a fixed, planar, diff or floating base.

    q lists the movable joints depth-first in URDF order, then the base's
    variables (``base_x, base_y, base_yaw``; floating:
    ``base_x .. base_z, base_qx .. base_qw``). Mimic joints are not variables.
    """

    @staticmethod
    def from_urdf(
        path: Union[str, PathLike[str]], base: BaseKind = "fixed", height: float = 0.0, mimic_limits: bool = True
    ) -> Model:
        """Reads a URDF file. ``FileNotFoundError``/``OSError`` if it cannot be
        read, ``ValueError`` for a bad URDF, base or height. With
        ``mimic_limits`` a mimic joint's limits also bound its leader."""
    @staticmethod
    def from_urdf_string(
        urdf: str, base: BaseKind = "fixed", height: float = 0.0, mimic_limits: bool = True
    ) -> Model:
        """Reads URDF text."""
    @property
    def name(self) -> str: ...
    @property
    def base(self) -> Literal["fixed", "planar", "diff", "floating"]: ...
    @property
    def nq(self) -> int:
        """Length of q."""
    @property
    def nv(self) -> int:
        """Length of q̇ (the columns of every row)."""
    @property
    def joint_names(self) -> list[str]:
        """Names of q's entries, ``base_*`` included."""
    @property
    def velocity_names(self) -> list[str]: ...
    @property
    def frame_names(self) -> list[str]:
        """Every frame (URDF link), the root first."""
    @property
    def joint_limits(self) -> tuple[Vector, Vector, Vector]:
        """``(lower, upper, velocity)`` of q's entries, ``±inf`` if unbounded."""
    @property
    def total_mass(self) -> float: ...
    def neutral(self) -> Vector:
        """The middle of each bounded joint range, 0 elsewhere."""
    def integrate(self, q: ArrayLike, qdot: ArrayLike, dt: float) -> Vector:
        """``q ⊕ q̇·dt`` as a new array."""
    def configuration(self, q: ArrayLike) -> Configuration:
        """The forward kinematics of every frame at q."""

class Configuration:
    """A model's state at one q: every frame's pose, computed once."""

    @property
    def q(self) -> Vector: ...
    @property
    def model(self) -> Model: ...
    def update(self, q: ArrayLike) -> None:
        """Recomputes the state at a new q in place."""
    def frame_pose(self, name: str) -> Pose:
        """``(position, quaternion_xyzw)`` of a frame in the world (``KeyError``
        for an unknown frame)."""
    def frame_pose_in_base(self, name: str) -> Pose: ...
    def frame_transform(self, name: str) -> Matrix:
        """The 4×4 transform world_from_frame."""
    def jacobian(self, name: str, expressed_in: Literal["world", "base", "local"] = "world") -> Matrix:
        """The (6, nv) Jacobian ``[v; ω]`` of the frame's origin."""
    def com(self) -> Vector:
        """The centre of mass in the world [m]."""

class Level:
    """A level of a Stack (``Stack.add_level``)."""

    @property
    def name(self) -> str: ...
    @property
    def index(self) -> int: ...

class RowsEntry:
    """Rows placed by ``Stack.add_rows``."""

    def set(self, A: ArrayLike, lo: Bounds, hi: Bounds) -> None:
        """Replaces the rows."""
    @property
    def rows(self) -> tuple[Matrix, Vector, Vector]: ...
    @property
    def name(self) -> str: ...
    enabled: bool
    weight: float

class LevelReport:
    """The report of one level of a solve."""

    @property
    def name(self) -> str: ...
    @property
    def rows(self) -> int: ...
    @property
    def slack_norm(self) -> float:
        """The norm of the level's row violations at the returned q̇."""
    @property
    def status(self) -> Status: ...
    @property
    def iterations(self) -> int: ...
    @property
    def time_us(self) -> float: ...
    @property
    def method(self) -> Literal["active_set", "clarabel"]: ...
    @property
    def warm_start(self) -> Literal["cold", "held", "adjusted", "rejected"]:
        """How the level used the last solve's working set."""

class Solution:
    """The answer of ``Stack.solve``."""

    @property
    def qdot(self) -> Vector:
        """The joint velocities q̇ (nv,)."""
    @property
    def levels(self) -> list[LevelReport]: ...
    def level(self, name: str) -> LevelReport:
        """The report of the named level (``KeyError`` if none)."""
    @property
    def time_us(self) -> float: ...
    @property
    def complete(self) -> bool: ...
    @property
    def all_solved(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]:
        """The JSON that ``solve_stack`` prints, as a dict."""

class Stack:
    """Levels of rows ``lo ≤ A·q̇ ≤ hi``, highest priority first.

    ``Stack(n)``: plain rows over n variables; ``Stack(model)``: rows, tasks
    and constraints over the model's nv velocities.
    """

    def __init__(self, n_or_model: Union[int, Model]) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def model(self) -> Optional[Model]: ...
    @property
    def level_names(self) -> list[str]: ...
    def add_level(self, name: str) -> Level:
        """Appends a level below the existing ones."""
    def add_rows(
        self,
        level: Level,
        A: ArrayLike,
        lo: Bounds,
        hi: Bounds,
        name: Optional[str] = None,
        weight: Optional[float] = None,
    ) -> RowsEntry:
        """Places rows ``lo ≤ A·q̇ ≤ hi``: A (m, n), lo and hi (m,)."""
    def add(self, level: Level, entry: Entry, name: Optional[str] = None, weight: Optional[float] = None) -> Any:
        """Places a task or constraint; returns the same object, now live."""
    def set_weights(self, w: ArrayLike) -> None:
        """Weights of the final minimal-norm step ``min Σ wᵢ q̇ᵢ²``."""
    def set_damping(self, level: Level, d: float) -> None:
        """Damps ``level`` (damped least squares, ``+ d² ‖q̇‖²``); 0 removes it."""
    def solve(
        self,
        cfg: Union[Configuration, ArrayLike, None] = None,
        *,
        method: MethodName = "active_set",
        deadline_us: Optional[float] = None,
        delta: Optional[float] = None,
    ) -> Solution:
        """Solves: ``solve()`` for plain rows, ``solve(cfg)`` for a model's."""
    def problem_json(self, cfg: Union[Configuration, ArrayLike, None] = None) -> str:
        """The assembled rows as the JSON problem ``solve_problem`` reads."""

class _EntryBase:
    @property
    def name(self) -> str: ...
    @property
    def in_stack(self) -> bool: ...
    enabled: bool
    weight: float

class _TaskBase(_EntryBase):
    gain: float
    """The feedback gain K [1/s]."""

class FrameTask(_TaskBase):
    """A frame's pose (position, orientation or both) toward a target."""

    def __init__(
        self,
        model: Model,
        frame: str,
        position: Optional[ArrayLike] = None,
        orientation_xyzw: Optional[ArrayLike] = None,
        gain: float = 10.0,
        *,
        expressed_in: Literal["world", "base"] = "world",
        point: Optional[ArrayLike] = None,
    ) -> None: ...
    @property
    def frame(self) -> str: ...
    def set_target(self, position: Optional[ArrayLike] = None, orientation_xyzw: Optional[ArrayLike] = None) -> None: ...
    def set_target_from_configuration(self, cfg: Union[Configuration, ArrayLike]) -> None: ...
    @property
    def target(self) -> tuple[Optional[Vector], Optional[Vector]]: ...
    def error(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class RelativeFrameTask(_TaskBase):
    """The pose of ``frame`` relative to ``relative_to`` (six rows)."""

    def __init__(
        self,
        model: Model,
        frame: str,
        relative_to: str,
        position: ArrayLike,
        orientation_xyzw: Optional[ArrayLike] = None,
        gain: float = 10.0,
    ) -> None: ...
    @property
    def frame(self) -> str: ...
    @property
    def relative_to(self) -> str: ...
    def set_target(self, position: Optional[ArrayLike] = None, orientation_xyzw: Optional[ArrayLike] = None) -> None: ...
    def set_target_from_configuration(self, cfg: Union[Configuration, ArrayLike]) -> None: ...
    @property
    def target(self) -> Pose: ...
    def error(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class BaseTask(_TaskBase):
    """A planar base's ``[x, y, yaw]`` toward a target."""

    def __init__(self, model: Model, target: ArrayLike, gain: float = 10.0) -> None: ...
    def set_target(self, target: ArrayLike) -> None: ...
    @property
    def target(self) -> Vector: ...
    def error(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class PostureTask(_TaskBase):
    """Variables of q toward targets (every variable, or ``joints``)."""

    def __init__(self, model: Model, q0: ArrayLike, gain: float = 1.0, *, joints: Optional[Sequence[str]] = None) -> None: ...
    def set_target(self, q0: ArrayLike) -> None: ...
    @property
    def columns(self) -> list[int]: ...
    @property
    def target(self) -> Vector: ...
    def error(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class ComTask(_TaskBase):
    """The centre of mass toward a target on the given axes."""

    def __init__(self, model: Model, target: ArrayLike, gain: float = 10.0, *, axes: str = "xyz") -> None: ...
    def set_target(self, target: ArrayLike) -> None: ...
    @property
    def target(self) -> Vector: ...
    def error(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class JointLimits(_EntryBase):
    """Position and speed limits of every variable (from the URDF).

    A planar or differential-drive base needs ``base_speeds`` ``[v_x, v_y,
    v_yaw]`` (``inf`` for none; ``v_y`` 0 for a differential drive): a URDF
    gives none, and the first solve fails naming them.
    """

    def __init__(self, model: Model, gain: float = 0.5, *, base_speeds: Optional[ArrayLike] = None) -> None: ...
    def set_speed_scale(self, scale: float) -> None: ...
    def bounds(self, cfg: Union[Configuration, ArrayLike]) -> tuple[Vector, Vector]: ...

class SelfCollision(_EntryBase):
    """Velocity dampers between the URDF's primitive collision bodies.

    Meshes are not read: with ``stand_in_radius`` a link given as meshes
    only gets a capsule of that radius to each child's origin;
    ``without_bodies`` names the links left without a body.
    """

    def __init__(
        self,
        model: Model,
        gain: float = 0.5,
        safety_distance: float = 0.03,
        *,
        samples: int = 200,
        threshold: Optional[float] = None,
        fraction: float = 0.5,
        seed: int = 1,
        stand_in_radius: Optional[float] = None,
    ) -> None: ...
    @property
    def bodies(self) -> list[str]: ...
    @property
    def without_bodies(self) -> list[str]: ...
    @property
    def pairs(self) -> list[tuple[str, str]]: ...
    @property
    def excluded(self) -> list[tuple[str, str, float]]: ...
    def distances(self, cfg: Union[Configuration, ArrayLike]) -> Vector: ...

class WorldCollision(_EntryBase):
    """Velocity dampers between the URDF's collision bodies and boxes fixed in the world."""

    def __init__(
        self,
        model: Model,
        gain: float = 0.5,
        safety_distance: float = 0.02,
        *,
        base_speeds: Optional[ArrayLike] = None,
    ) -> None: ...
    @property
    def bodies(self) -> list[str]: ...
    def set_boxes(self, boxes: Sequence[tuple[ArrayLike, ...]]) -> None: ...
    def set_ignored(self, bodies: Sequence[str]) -> None: ...
    @property
    def nearest(self) -> Optional[tuple[str, int, float]]: ...

def solve_problem(
    json_text: str,
    *,
    method: MethodName = "active_set",
    deadline_us: Optional[float] = None,
    delta: Optional[float] = None,
) -> dict[str, Any]:
    """Solves a JSON problem; the dict equals ``json.loads`` of what
    ``solve_stack`` prints for it."""
