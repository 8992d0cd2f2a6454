"""Builder of 6-UPS Gough-Stewart platforms from geometric parameters.

Each leg: a universal joint at the base (two revolute joints with intersecting, orthogonal
axes), an actuated prismatic joint along the leg, and a spherical joint at the platform (three
revolute joints through the platform anchor). The result is the general model dict of
docs/formats.md, so everything downstream treats a hexapod like any other PKM.
"""

from __future__ import annotations

import numpy as np

from seapkm.pkm import Pkm, model_from_dict, rpy_matrix

__all__ = ["gough_stewart", "gough_stewart_spec", "anchors_on_circle", "hexapod_anchor_angles", "cylinder_inertia"]


def anchors_on_circle(radius: float, angles_deg, z: float = 0.0) -> np.ndarray:
    """(6, 3) points on a circle of the given radius at the given angles (degrees)."""
    a = np.radians(np.asarray(angles_deg, dtype=float))
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.full(a.shape, z)])


def paired_angles(centres_deg, half_spacing_deg) -> list[float]:
    """Six angles, two around each of three centres: c - s, c + s."""
    out = []
    for c in centres_deg:
        out += [c - half_spacing_deg, c + half_spacing_deg]
    return out


def hexapod_anchor_angles(base_half_angle: float, platform_half_angle: float, rotation: float = 0.0):
    """Angles (degrees) of the usual 6-6 hexapod layout, ordered leg by leg.

    Base pairs are centred at 0, 120, 240 degrees (+ rotation), platform pairs half-way between
    them; each base anchor connects to the nearest platform anchor, so neighbouring legs cross
    in a V. (Connecting every leg in the same rotational sense instead gives an actuator matrix
    that is singular at home.)
    """
    base, platform = [], []
    for c in (0.0, 120.0, 240.0):
        c += rotation
        base += [c - base_half_angle, c + base_half_angle]
        platform += [c - 60.0 + platform_half_angle, c + 60.0 - platform_half_angle]
    return base, platform


def cylinder_inertia(mass: float, radius: float, length: float, axis) -> np.ndarray:
    """Inertia about the COM of a solid cylinder with the given axis (world)."""
    d = np.asarray(axis, float) / np.linalg.norm(axis)
    axial = 0.5 * mass * radius**2
    transverse = mass * (3 * radius**2 + length**2) / 12.0
    return transverse * (np.eye(3) - np.outer(d, d)) + axial * np.outer(d, d)


def _unit(v):
    return v / np.linalg.norm(v)


def _leg_frame(d):
    """Two unit vectors normal to the leg direction d: u1 horizontal, u2 = d x u1."""
    u1 = np.cross([0.0, 0.0, 1.0], d)
    if np.linalg.norm(u1) < 1e-6:  # vertical leg
        u1 = np.array([1.0, 0.0, 0.0])
    u1 = _unit(u1)
    return u1, _unit(np.cross(d, u1))


def gough_stewart_spec(
    base_points,
    platform_points,
    home_height: float,
    *,
    platform_rpy=(0.0, 0.0, 0.0),
    platform_mass: float = 10.0,
    platform_com=(0.0, 0.0, 0.0),
    platform_inertia=((0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.15)),
    cylinder_mass: float = 1.0,
    cylinder_radius: float = 0.025,
    cylinder_length: float = 0.2,
    cylinder_com_offset: float = 0.1,
    rod_mass: float = 0.4,
    rod_radius: float = 0.01,
    rod_length: float = 0.2,
    rod_com_offset: float = 0.1,
    ucross_mass: float = 0.05,
    ucross_inertia: float = 2e-5,
    stiffness=5e4,
    motor_inertia=40.0,
    motor_damping=0.0,
    stroke=(-0.05, 0.05),
    gravity=(0.0, 0.0, -9.81),
    name: str = "gough-stewart",
    leg_names=None,
) -> dict:
    """Model dict of a 6-UPS platform.

    base_points: (6, 3) U centres, world. platform_points: (6, 3) S centres in the platform frame.
    home_height: z of the platform frame at home. cylinder_*: the leg's lower part (moves with the
    U joint), COM at ``cylinder_com_offset`` from the U centre along the leg; rod_*: the upper part
    (moves with the prismatic joint), COM ``rod_com_offset`` below the S centre; ucross_*: the U
    cross (moves with the first U axis). stiffness, motor_inertia, motor_damping: SEA parameters
    per leg (scalars or 6 values). stroke: prismatic limits relative to the home length (m).
    """
    B = np.asarray(base_points, float)
    P = np.asarray(platform_points, float)
    if B.shape != (6, 3):
        raise ValueError(f"base_points: expected shape (6, 3), got {B.shape}")
    if P.shape != (6, 3):
        raise ValueError(f"platform_points: expected shape (6, 3), got {P.shape}")
    R_home = rpy_matrix(platform_rpy)
    origin = np.array([0.0, 0.0, float(home_height)])
    limbs = []
    for i in range(6):
        b = B[i]
        s = origin + R_home @ P[i]
        d = _unit(s - b)
        u1, u2 = _leg_frame(d)
        # S axes: an orthonormal triad turned away from the leg so that the first and third axes
        # are 90 degrees from alignment (the S joint's own singularity) at home
        e4, e5, e6 = u1, u2, d
        cyl_com = b + cylinder_com_offset * d
        rod_com = s - rod_com_offset * d
        joints = [
            {"type": "revolute", "axis": u1.tolist(), "point": b.tolist()},
            {"type": "revolute", "axis": u2.tolist(), "point": b.tolist()},
            {"type": "prismatic", "axis": d.tolist(), "actuated": True, "limits": [float(stroke[0]), float(stroke[1])]},
            {"type": "revolute", "axis": e4.tolist(), "point": s.tolist()},
            {"type": "revolute", "axis": e5.tolist(), "point": s.tolist()},
            {"type": "revolute", "axis": e6.tolist(), "point": s.tolist()},
        ]
        bodies = [
            {"mass": float(ucross_mass), "com": b.tolist(), "inertia": (ucross_inertia * np.eye(3)).tolist()},
            {"mass": float(cylinder_mass), "com": cyl_com.tolist(),
             "inertia": cylinder_inertia(cylinder_mass, cylinder_radius, cylinder_length, d).tolist()},
            {"mass": float(rod_mass), "com": rod_com.tolist(),
             "inertia": cylinder_inertia(rod_mass, rod_radius, rod_length, d).tolist()},
            {"mass": 0},
            {"mass": 0},
            {"mass": 0},
        ]
        limbs.append({
            "name": leg_names[i] if leg_names else f"leg{i + 1}",
            "joints": joints,
            "bodies": bodies,
            "attach": P[i].tolist(),
        })

    def per_leg(v, what):
        a = np.broadcast_to(np.asarray(v, float), (6,))
        return [float(x) for x in a]

    return {
        "seapkm": 1,
        "name": name,
        "gravity": [float(g) for g in gravity],
        "platform": {
            "position": origin.tolist(),
            "rpy": [float(r) for r in platform_rpy],
            "mass": float(platform_mass),
            "com": [float(c) for c in platform_com],
            "inertia": np.asarray(platform_inertia, float).tolist(),
        },
        "limbs": limbs,
        "actuators": {
            "stiffness": per_leg(stiffness, "stiffness"),
            "motor_inertia": per_leg(motor_inertia, "motor_inertia"),
            "motor_damping": per_leg(motor_damping, "motor_damping"),
        },
    }


def gough_stewart(base_points=None, platform_points=None, home_height: float = 0.5, *, base_radius=None,
                  base_angles=None, platform_radius=None, platform_angles=None, **kwargs) -> Pkm:
    """A 6-UPS Gough-Stewart platform as a :class:`seapkm.Pkm`.

    Give the anchors either as points (``base_points`` (6, 3) world, ``platform_points`` (6, 3)
    platform frame) or as radii and angles in degrees (``base_radius, base_angles,
    platform_radius, platform_angles``). Other keywords: see :func:`gough_stewart_spec`.
    """
    if base_points is None:
        if base_radius is None or base_angles is None:
            raise ValueError("base_points: give base_points or base_radius and base_angles")
        base_points = anchors_on_circle(base_radius, base_angles)
    if platform_points is None:
        if platform_radius is None or platform_angles is None:
            raise ValueError("platform_points: give platform_points or platform_radius and platform_angles")
        platform_points = anchors_on_circle(platform_radius, platform_angles)
    return model_from_dict(gough_stewart_spec(base_points, platform_points, home_height, **kwargs))
