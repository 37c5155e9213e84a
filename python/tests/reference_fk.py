"""An independent forward kinematics in NumPy, read straight from the URDF
with xml.etree: the reference the binding's poses are checked against."""

import xml.etree.ElementTree as ET

import numpy as np


def rpy_matrix(r, p, y):
    """URDF's roll-pitch-yaw: Rz(y) @ Ry(p) @ Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_angle(axis, angle):
    """Rodrigues' rotation about the unit ``axis``."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def homogeneous(rotation, translation):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def _floats(text, default):
    return np.array([float(v) for v in text.split()]) if text else np.array(default, dtype=float)


class ReferenceArm:
    """A serial or tree URDF of revolute, continuous and fixed joints."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.links = [link.get("name") for link in root.findall("link")]
        self.joints = {}
        children = set()
        for j in root.findall("joint"):
            origin = j.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, [0, 0, 0])
            rpy = _floats(origin.get("rpy") if origin is not None else None, [0, 0, 0])
            axis_el = j.find("axis")
            axis = _floats(axis_el.get("xyz") if axis_el is not None else None, [1, 0, 0])
            child = j.find("child").get("link")
            children.add(child)
            self.joints[child] = {
                "name": j.get("name"),
                "type": j.get("type"),
                "parent": j.find("parent").get("link"),
                "origin": homogeneous(rpy_matrix(*rpy), xyz),
                "axis": axis / np.linalg.norm(axis),
            }
        self.root = next(link for link in self.links if link not in children)
        self.masses = {}
        for link in root.findall("link"):
            inertial = link.find("inertial")
            if inertial is not None:
                origin = inertial.find("origin")
                com = _floats(origin.get("xyz") if origin is not None else None, [0, 0, 0])
                self.masses[link.get("name")] = (float(inertial.find("mass").get("value")), com)
        # Movable joints depth-first in document order (a serial chain here).
        self.variables = [j["name"] for j in self.joints.values() if j["type"] != "fixed"]

    def poses(self, q, world_from_root=None):
        """world_from_link (4x4) for every link at joint values ``q``."""
        values = dict(zip(self.variables, q))
        out = {self.root: np.eye(4) if world_from_root is None else world_from_root}
        pending = [link for link in self.links if link != self.root]
        while pending:
            for link in list(pending):
                j = self.joints[link]
                if j["parent"] in out:
                    t = out[j["parent"]] @ j["origin"]
                    if j["type"] != "fixed":
                        t = t @ homogeneous(axis_angle(j["axis"], values[j["name"]]), np.zeros(3))
                    out[link] = t
                    pending.remove(link)
        return out

    def position(self, q, link):
        return self.poses(q)[link][:3, 3]

    def com(self, q):
        poses = self.poses(q)
        total = sum(m for m, _ in self.masses.values())
        return sum(m * (poses[link] @ np.append(c, 1.0))[:3] for link, (m, c) in self.masses.items()) / total


def quat_xyzw(rotation):
    """The unit quaternion [x, y, z, w] (w >= 0) of a rotation matrix."""
    m = rotation
    tr = np.trace(m)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.zeros(4)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    return q if q[3] >= 0 else -q


def rotation_of(q_xyzw):
    x, y, z, w = q_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_angle(a, b):
    """The angle [rad] of the rotation between two rotation matrices."""
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))
