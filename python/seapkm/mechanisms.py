"""Builders of lower-mobility and redundant PKMs: planar 3-RRR, five-bar, Delta (3-RUU), planar 4-RRR.

Each builder returns a plain model dict (version 1 of docs/formats.md, with the fields for general
mechanisms: ``platform.task``, any number of limbs with 1..6 joints, any number of actuated joints,
``actuators.redundancy``). Everything is described at home in world coordinates: joint axes and
points, body centres of mass, inertia tensors about the centre of mass with world axes. Only
numpy is used here, so the geometry can be checked without the compiled core.

Conventions of the builders:

- planar mechanisms lie in the world xy plane (a vertical plane: gravity ``[0, -9.81, 0]`` is in
  the plane of motion), all joint axes along +z, all joint points at z = 0;
- links are uniform rods (solid cylinders of small radius) with their centre of mass half-way
  between their two joints; joint housings, bearings and fasteners are lumped into the rod mass;
- the body after a limb's last joint is the platform itself (the terminal frame), so the last
  joint's own body is massless; the platform mass is in ``platform``;
- SEA parameters (``stiffness``, ``motor_inertia``, ``motor_damping``) are scalars (the same for
  every actuator) or one value per actuated joint, in limb order.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "planar_3rrr",
    "planar_4rrr_redundant",
    "planar_nrrr",
    "five_bar",
    "delta_3ruu",
    "rod_inertia",
    "polygon_plate_inertia",
    "disk_inertia",
    "two_link_elbow",
]

_Z = np.array([0.0, 0.0, 1.0])


# --- inertia helpers --------------------------------------------------------------------------------


def rod_inertia(mass: float, length: float, axis, radius: float = 0.0) -> np.ndarray:
    """Inertia about the COM of a uniform solid cylinder (a rod when ``radius`` is small), world axes.

    Transverse moment ``m (3 r^2 + L^2) / 12``, axial ``m r^2 / 2``.
    """
    d = np.asarray(axis, float)
    d = d / np.linalg.norm(d)
    axial = 0.5 * mass * radius**2
    transverse = mass * (3.0 * radius**2 + length**2) / 12.0
    return transverse * (np.eye(3) - np.outer(d, d)) + axial * np.outer(d, d)


def polygon_plate_inertia(mass: float, circumradius: float, sides: int, thickness: float = 0.0) -> np.ndarray:
    """Inertia about the centroid of a regular polygonal plate in the xy plane (normal z).

    ``Izz = m R^2 (1 + 2 cos^2(pi / n)) / 6`` (n = 3: ``m R^2 / 4``, n = 4: ``m R^2 / 3``);
    the in-plane moments are ``Izz / 2 + m t^2 / 12``.
    """
    izz = mass * circumradius**2 * (1.0 + 2.0 * math.cos(math.pi / sides) ** 2) / 6.0
    ixx = 0.5 * izz + mass * thickness**2 / 12.0
    return np.diag([ixx, ixx, izz])


def disk_inertia(mass: float, radius: float, thickness: float = 0.0) -> np.ndarray:
    """Inertia about the centre of a solid disk with its axis along z."""
    ixx = mass * (3.0 * radius**2 + thickness**2) / 12.0
    return np.diag([ixx, ixx, 0.5 * mass * radius**2])


# --- small helpers ------------------------------------------------------------------------------------


def _f(v):
    """Plain Python floats (nested lists) from numpy arrays or scalars; round-off below 1e-15
    (cos 90 deg) and -0.0 become 0.0, so the files show the symmetry."""
    a = np.asarray(v, float)
    if a.ndim == 0:
        return 0.0 if abs(float(a)) < 1e-15 else float(a)
    return [_f(x) for x in a]


def _per_actuator(value, n: int, what: str) -> list:
    a = np.asarray(value, float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{what}: expected a number or {n} numbers, got shape {a.shape}")
    return [float(x) for x in a]


def _revolute(axis, point, *, actuated=False, limits=None, name=None) -> dict:
    j = {"type": "revolute", "axis": _f(np.asarray(axis, float) / np.linalg.norm(axis)), "point": _f(point)}
    if name:
        j["name"] = name
    if actuated:
        j["actuated"] = True
    if limits is not None:
        lo, hi = float(limits[0]), float(limits[1])
        if not lo <= 0.0 <= hi:
            raise ValueError(f"{name or 'joint'} limits [{lo}, {hi}] must contain the home value 0")
        j["limits"] = [lo, hi]
    return j


def _rod_body(mass, a, b, radius, name=None) -> dict:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if mass == 0:
        return {"mass": 0} if name is None else {"name": name, "mass": 0}
    body = {"mass": float(mass), "com": _f(0.5 * (a + b)),
            "inertia": _f(rod_inertia(mass, np.linalg.norm(b - a), b - a, radius))}
    if name:
        body = {"name": name, **body}
    return body


def _actuators(n: int, stiffness, motor_inertia, motor_damping) -> dict:
    return {
        "stiffness": _per_actuator(stiffness, n, "stiffness"),
        "motor_inertia": _per_actuator(motor_inertia, n, "motor_inertia"),
        "motor_damping": _per_actuator(motor_damping, n, "motor_damping"),
    }


def two_link_elbow(base, tip, l1: float, l2: float, sign: float = 1.0) -> np.ndarray:
    """Elbow point of a planar two-link chain (xy plane) from ``base`` to ``tip``.

    ``sign`` +1 puts the elbow to the left of the base -> tip line (counter-clockwise about +z),
    -1 to the right. Raises when the tip is out of reach.
    """
    base, tip = np.asarray(base, float), np.asarray(tip, float)
    d_vec = tip - base
    d = float(np.linalg.norm(d_vec))
    if not abs(l1 - l2) < d < l1 + l2:
        raise ValueError(f"two_link_elbow: distance {d:.4g} m out of reach of links {l1:.4g} + {l2:.4g} m")
    e = d_vec / d
    a = (l1**2 - l2**2 + d**2) / (2.0 * d)
    h = math.sqrt(max(l1**2 - a**2, 0.0))
    return base + a * e + sign * h * np.cross(_Z, e)


def _elbow_limits(base, elbow, tip, margin: float):
    """Limits of a planar elbow revolute (axis +z) that keep the two links from folding or
    stretching straight: the relative link angle stays in (margin, pi - margin) on its side."""
    u = np.asarray(elbow) - np.asarray(base)
    w = np.asarray(tip) - np.asarray(elbow)
    phi0 = math.atan2(float(np.cross(u, w)[2]), float(np.dot(u, w)))  # signed angle u -> w about z
    if phi0 > 0:
        return (margin - phi0, math.pi - margin - phi0)
    return (-math.pi + margin - phi0, -margin - phi0)


# --- planar n-RRR -------------------------------------------------------------------------------------


def planar_nrrr(
    n_limbs: int = 3,
    *,
    base_radius: float = 0.25,
    platform_radius: float = 0.06,
    proximal_length: float = 0.14,
    distal_length: float = 0.14,
    first_angle_deg: float = 90.0,
    elbow_sign: float = 1.0,
    proximal_mass: float = 0.25,
    distal_mass: float = 0.15,
    link_radius: float = 0.01,
    platform_mass: float = 0.5,
    platform_thickness: float = 0.01,
    base_limits=(-math.pi / 2, math.pi / 2),
    elbow_margin: float = 0.15,
    stiffness=200.0,
    motor_inertia=0.02,
    motor_damping=0.05,
    gravity=(0.0, -9.81, 0.0),
    redundancy: str | None = None,
    weights=None,
    name: str | None = None,
) -> dict:
    """Symmetric planar n-RRR in the vertical world xy plane, task ``[x, y, c]``.

    Geometry: limb i's actuated base revolute at ``base_radius`` from the origin at angle
    ``first_angle_deg + 360 i / n`` (degrees from +x), its platform joint at ``platform_radius``
    from the platform centre on the same ray (the platform home position is the origin, its
    frame world-aligned), the elbow between them with links ``proximal_length`` and
    ``distal_length``, bent to the left of the base -> platform-joint line (``elbow_sign`` +1) in
    every limb, so the mechanism is n-fold symmetric about z. All axes along +z, all points at z = 0.

    Masses: joint 1's body is the proximal link (``proximal_mass``, a rod from the base joint to
    the elbow, COM at its middle), joint 2's body the distal link (``distal_mass``, elbow to
    platform joint), joint 3's body is massless (the platform follows it). The platform is a
    regular n-gon plate (``platform_mass``, circumradius ``platform_radius``, thickness
    ``platform_thickness``), COM at its centre. Gravity lies in the plane of motion.

    Limits: actuated base joints ``base_limits``; elbows ``elbow_margin`` (rad) short of folding
    flat or stretching straight; platform joints free.
    """
    if n_limbs < 2:
        raise ValueError("n_limbs: at least 2")
    limbs = []
    for i in range(n_limbs):
        ang = math.radians(first_angle_deg + 360.0 * i / n_limbs)
        ray = np.array([math.cos(ang), math.sin(ang), 0.0])
        b = base_radius * ray
        p = platform_radius * ray
        e = two_link_elbow(b, p, proximal_length, distal_length, elbow_sign)
        joints = [
            _revolute(_Z, b, actuated=True, limits=base_limits, name=f"base{i + 1}"),
            _revolute(_Z, e, limits=_elbow_limits(b, e, p, elbow_margin), name=f"elbow{i + 1}"),
            _revolute(_Z, p, name=f"pin{i + 1}"),
        ]
        bodies = [
            _rod_body(proximal_mass, b, e, link_radius, f"proximal{i + 1}"),
            _rod_body(distal_mass, e, p, link_radius, f"distal{i + 1}"),
            {"mass": 0},
        ]
        limbs.append({"name": f"limb{i + 1}", "attach": _f(p), "joints": joints, "bodies": bodies})
    actuators = _actuators(n_limbs, stiffness, motor_inertia, motor_damping)
    if redundancy is not None:
        actuators["redundancy"] = redundancy
        if weights is not None:
            actuators["weights"] = _per_actuator(weights, n_limbs, "weights")
    elif n_limbs > 3:
        raise ValueError("redundancy: more actuators than task coordinates needs redundancy: minimum-norm")
    return {
        "seapkm": 1,
        "name": name or f"planar-{n_limbs}rrr",
        "gravity": _f(gravity),
        "platform": {
            "position": [0.0, 0.0, 0.0],
            "rpy": [0.0, 0.0, 0.0],
            "task": ["x", "y", "c"],
            "mass": float(platform_mass),
            "com": [0.0, 0.0, 0.0],
            "inertia": _f(polygon_plate_inertia(platform_mass, platform_radius, n_limbs, platform_thickness)),
        },
        "limbs": limbs,
        "actuators": actuators,
    }


def planar_3rrr(**kwargs) -> dict:
    """Symmetric planar 3-RRR (three actuated base revolutes, SEAs), task ``[x, y, c]``.

    Defaults: base radius 0.25 m, platform (triangle) circumradius 0.06 m, proximal and distal
    links 0.14 m (elbows bent about 85 degrees at home), limbs at 90, 210, 330 degrees; proximal
    links 0.25 kg, distal links 0.15 kg, the triangular plate 0.5 kg. Keywords: see
    :func:`planar_nrrr`.
    """
    kwargs.setdefault("name", "planar-3rrr")
    return planar_nrrr(3, **kwargs)


def planar_4rrr_redundant(*, redundancy: str = "minimum-norm", weights=None, **kwargs) -> dict:
    """The planar 3-RRR with a fourth actuated limb: four RRR limbs 90 degrees apart, a square
    platform plate, four actuators for the three task coordinates ``[x, y, c]``, solved with
    ``redundancy: minimum-norm`` (``weights`` optional, one per actuator). Other keywords and the
    masses: see :func:`planar_nrrr`.
    """
    kwargs.setdefault("name", "planar-4rrr-redundant")
    return planar_nrrr(4, redundancy=redundancy, weights=weights, **kwargs)


# --- five-bar -----------------------------------------------------------------------------------------


def five_bar(
    *,
    base_distance: float = 0.15,
    proximal_length: float = 0.16,
    distal_length: float = 0.22,
    home_height: float = 0.26,
    proximal_mass: float = 0.25,
    distal_mass: float = 0.15,
    link_radius: float = 0.01,
    base_limits=(-math.pi / 2, math.pi / 2),
    elbow_margin: float = 0.15,
    stiffness=200.0,
    motor_inertia=0.02,
    motor_damping=0.05,
    gravity=(0.0, -9.81, 0.0),
    name: str = "five-bar",
) -> dict:
    """Planar five-bar (2-RRR sharing the end pin) in the vertical world xy plane, task ``[x, y]``.

    Geometry: actuated base revolutes at ``(-base_distance / 2, 0, 0)`` (limb 1) and
    ``(+base_distance / 2, 0, 0)`` (limb 2), the end pin at ``(0, home_height, 0)`` above them,
    elbows outward (limb 1's to the left, limb 2's to the right: the "+-" working mode, far from
    both the serial and the parallel singularities). All axes along +z.

    Masses: joint 1's body the proximal link (``proximal_mass``), joint 2's body the distal link
    (``distal_mass``), both rods with the COM at their middle; joint 3's body (the pin) massless.
    The platform is the end pin itself and is MASSLESS (mass 0, zero inertia): it is free to turn
    about its own axis, which no task coordinate describes, and that is admissible only because
    it carries no inertia. A tool or payload at the pin must be lumped into a distal link.
    """
    b1 = np.array([-0.5 * base_distance, 0.0, 0.0])
    b2 = np.array([0.5 * base_distance, 0.0, 0.0])
    p = np.array([0.0, home_height, 0.0])
    limbs = []
    # limb 1 (left): elbow to the left of b1 -> p, i.e. counter-clockwise side; limb 2 mirrored
    for i, (b, sign) in enumerate(((b1, 1.0), (b2, -1.0))):
        e = two_link_elbow(b, p, proximal_length, distal_length, sign)
        joints = [
            _revolute(_Z, b, actuated=True, limits=base_limits, name=f"base{i + 1}"),
            _revolute(_Z, e, limits=_elbow_limits(b, e, p, elbow_margin), name=f"elbow{i + 1}"),
            _revolute(_Z, p, name=f"pin{i + 1}"),
        ]
        bodies = [
            _rod_body(proximal_mass, b, e, link_radius, f"proximal{i + 1}"),
            _rod_body(distal_mass, e, p, link_radius, f"distal{i + 1}"),
            {"mass": 0},
        ]
        limbs.append({"name": f"limb{i + 1}", "attach": [0.0, 0.0, 0.0], "joints": joints, "bodies": bodies})
    return {
        "seapkm": 1,
        "name": name,
        "gravity": _f(gravity),
        "platform": {
            "position": _f(p),
            "rpy": [0.0, 0.0, 0.0],
            "task": ["x", "y"],
            "mass": 0.0,
            "com": [0.0, 0.0, 0.0],
            "inertia": _f(np.zeros((3, 3))),
        },
        "limbs": limbs,
        "actuators": _actuators(2, stiffness, motor_inertia, motor_damping),
    }


# --- Delta (3-RUU) ------------------------------------------------------------------------------------


def delta_3ruu(
    *,
    base_radius: float = 0.20,
    platform_radius: float = 0.05,
    upper_arm_length: float = 0.25,
    forearm_length: float = 0.55,
    home_arm_angle_deg: float = 25.0,
    first_angle_deg: float = 90.0,
    upper_arm_mass: float = 0.35,
    upper_arm_radius: float = 0.015,
    forearm_rod_mass: float = 0.08,
    forearm_rod_radius: float = 0.006,
    forearm_spacing: float = 0.06,
    platform_mass: float = 0.4,
    platform_disk_radius: float = 0.07,
    platform_thickness: float = 0.01,
    arm_limits=(-0.9, 1.0),
    bend_limits=(-1.2, 1.2),
    swing_limits=(-0.6, 0.6),
    stiffness=400.0,
    motor_inertia=0.05,
    motor_damping=0.1,
    gravity=(0.0, 0.0, -9.81),
    name: str = "delta-3ruu",
) -> dict:
    """Delta-type translational robot as 3-RUU limbs, task ``[x, y, z]``; base above, platform below.

    Geometry: limb i's actuated revolute at ``base_radius`` from the origin (the base plane z = 0)
    on the ray at ``first_angle_deg + 120 i`` degrees, axis ``t`` tangent to the base circle
    (counter-clockwise); the upper arm (``upper_arm_length``) points outward and
    ``home_arm_angle_deg`` below the horizontal at home; the forearm (the parallelogram,
    ``forearm_length``) runs from the elbow to the platform point at ``platform_radius`` from the
    platform centre on the same ray. The platform home position is on the z axis below the base,
    where the forearm lengths close. Joints: 1 actuated revolute (``t``, base), 2-3 the elbow U
    (``t``, then ``n = w x t`` with ``w`` the forearm direction), 4-5 the platform U (``n``, then
    ``t``). With both U's middle axes parallel (``n``) the limb's constraint wrench is a pure
    couple along its forearm, and three non-coplanar forearms keep the platform orientation fixed:
    the equivalent of the parallelogram's kinematics.

    Masses: the upper arm (``upper_arm_mass``, a rod, COM at its middle) is joint 1's body; the
    parallelogram's two rods (``forearm_rod_mass`` each, ``forearm_spacing`` apart along ``t``) are
    lumped on joint 3's body (the body after the elbow U's first axis, i.e. the forearm), COM at the
    forearm's middle; the U crosses (bodies 2, 4, 5) are massless. The platform is a disk
    (``platform_mass``, radius ``platform_disk_radius``) with its COM at the platform frame origin.

    Limits: ``arm_limits`` on the actuated joint (positive lowers the arm), ``bend_limits`` on the
    U axes parallel to ``t`` (elbow bend, platform tilt of the parallelogram), ``swing_limits`` on the
    ``n`` axes (sideways swing of the parallelogram: the ball joints' cone).
    """
    alpha = math.radians(home_arm_angle_deg)
    radial = base_radius + upper_arm_length * math.cos(alpha) - platform_radius
    if radial >= forearm_length:
        raise ValueError("forearm_length: too short to reach below the elbow")
    height = upper_arm_length * math.sin(alpha) + math.sqrt(forearm_length**2 - radial**2)
    origin = np.array([0.0, 0.0, -height])
    limbs = []
    for i in range(3):
        ang = math.radians(first_angle_deg + 120.0 * i)
        u = np.array([math.cos(ang), math.sin(ang), 0.0])
        t = np.cross(_Z, u)  # tangent, counter-clockwise
        b = base_radius * u
        e = b + upper_arm_length * (math.cos(alpha) * u - math.sin(alpha) * _Z)
        p = origin + platform_radius * u
        w = (p - e) / np.linalg.norm(p - e)
        n = np.cross(w, t)
        n /= np.linalg.norm(n)
        joints = [
            _revolute(t, b, actuated=True, limits=arm_limits, name=f"arm{i + 1}"),
            _revolute(t, e, limits=bend_limits, name=f"elbow_bend{i + 1}"),
            _revolute(n, e, limits=swing_limits, name=f"elbow_swing{i + 1}"),
            _revolute(n, p, limits=swing_limits, name=f"wrist_swing{i + 1}"),
            _revolute(t, p, limits=bend_limits, name=f"wrist_bend{i + 1}"),
        ]
        # the two parallel rods of the parallelogram, +-spacing/2 along t: rod inertias plus the
        # parallel-axis term of their offset from the common COM
        m2 = 2.0 * forearm_rod_mass
        fore_inertia = 2.0 * rod_inertia(forearm_rod_mass, forearm_length, w, forearm_rod_radius) + \
            m2 * (0.5 * forearm_spacing) ** 2 * (np.eye(3) - np.outer(t, t))
        bodies = [
            _rod_body(upper_arm_mass, b, e, upper_arm_radius, f"upper_arm{i + 1}"),
            {"mass": 0},
            {"name": f"forearm{i + 1}", "mass": float(m2), "com": _f(0.5 * (e + p)), "inertia": _f(fore_inertia)},
            {"mass": 0},
            {"mass": 0},
        ]
        limbs.append({"name": f"limb{i + 1}", "attach": _f(platform_radius * u), "joints": joints, "bodies": bodies})
    return {
        "seapkm": 1,
        "name": name,
        "gravity": _f(gravity),
        "platform": {
            "position": _f(origin),
            "rpy": [0.0, 0.0, 0.0],
            "task": ["x", "y", "z"],
            "mass": float(platform_mass),
            "com": [0.0, 0.0, 0.0],
            "inertia": _f(disk_inertia(platform_mass, platform_disk_radius, platform_thickness)),
        },
        "limbs": limbs,
        "actuators": _actuators(3, stiffness, motor_inertia, motor_damping),
    }
