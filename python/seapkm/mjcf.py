"""MJCF (MuJoCo XML) export of a seapkm PKM: the same mechanism for an independent simulator.

Works for any seapkm model (any number of limbs of any length, any task coordinates, any actuated
joints, redundant actuation); `closure_plan` says how a model's loops are closed.

Construction (`to_mjcf`):

- **Frames.** seapkm describes every joint and body in world coordinates at home (all joint values
  zero). The export gives every limb body a frame that coincides with the world frame at home
  (nested bodies with ``pos="0 0 0"`` and no rotation), so joint points/axes and body COMs/inertias
  are written exactly as they appear in the model: hinge ``pos`` = joint point, ``axis`` = joint
  axis; ``<inertial pos=COM fullinertia=inertia about the COM>``. MuJoCo hinge/slide coordinates
  are then seapkm's joint values (same sign, zero at home), ``qpos0`` is the home configuration.
  A massless body *between* two joints (a U cross without mass, the Delta's elbow and wrist U) is
  not exported as a body: its joint goes on the next body, as the first of that body's joints
  (MuJoCo composes a body's joints in order, the same product of exponentials), so it needs no
  stand-in mass.
- **Platform.** A free body (``<freejoint/>``) whose frame is seapkm's platform frame (``pos`` and
  ``quat`` = home pose), with the platform's mass, COM and inertia in platform coordinates. A
  massless platform closed by connects at one point (the five-bar's end pin) gets no body at all
  (MuJoCo's moving bodies need mass, and the pin's free rotation moves nothing): limb 0's last
  body carries the site ``platform`` at the pin and the other limbs' connects close on it.
- **Loop closure, ``connect``.** In seapkm the frame after a limb's last joint *is* the platform
  frame. When the last m = 3, 2 or 1 joints of a limb are revolute joints through one point with
  independent axes, none actuated, and the bodies between them massless, the export keeps the
  joints before them as a body chain and closes the loop by MuJoCo's ball constraint
  ``<equality><connect>`` between the last kept body and the platform at that point -- *if* this
  leaves the mechanism's mobility unchanged: the home velocity constraints (joint screws) of the
  candidate export must have the nullity of the exact joint-by-joint export (limbs tried in order,
  largest m first). The massless bodies between the dropped joints transmit only a force through
  the point; the last body moves rigidly with the platform, so its mass properties (if any) are
  merged into the platform's. Cases: the S of a UPS leg (m = 3, a ball: always equivalent); the
  platform pin of a planar RRR limb (m = 1: the ball's two extra rotations are fixed by the other
  limbs' points, which hold the platform in its plane; a fourth limb, as in the redundant 4-RRR,
  adds one redundant out-of-plane constraint row, harmless: MuJoCo regularises it, the tests solve
  by least squares); not the wrist U of a Delta limb (a ball there frees the platform orientation:
  mobility 6 instead of 3) -> weld. Keeping the dropped hinges plus a connect would instead leave
  bodies constrained twice (redundant rows) and need stand-in masses.
- **Loop closure, ``weld`` (all other limbs).** The limb is exported joint by joint and its last
  body welded to the platform (``<equality><weld>``, relative pose from the home configuration).
  A massless last body moves rigidly with the platform: it gets an equal share 1/(n+1) of the
  platform's mass properties (n such limbs; the platform body keeps its share), exact for the
  rigid weld. A tiny stand-in there would not do: MuJoCo's constraint softness scales with the
  bodies' inverse inertia, and with 1e-12 kg m^2 on the Delta's wrist bodies the platform turned
  by ~0.5 rad in 0.5 s of forward simulation (measured; with the shares it stays within 1e-6 rad).
- **Stand-ins.** MuJoCo rejects moving bodies without mass; where a massless body remains (the
  last kept body of a connect limb, the bodies of a massless platform with welds, the SEA motor
  bodies) it gets ``massless_mass`` (default 1e-9 kg) and ``massless_inertia`` (1e-12 kg m^2,
  isotropic), also the floor of any inertia with a smaller eigenvalue. Their forces are of order
  1e-9 N against actuator forces of tens of N (measured in tests/python/test_mujoco_*.py); the
  example models need stand-ins only on the SEA motor bodies.
- **Actuation.** A ``<motor>`` with gear 1 and no control limits on each actuated joint: its
  control is seapkm's u (the generalised force of the actuated joint along its axis), actuators in
  seapkm's order (limb order, then joint order).
- **SEA (``sea=True``, for the closed-loop simulation).** For each actuator a motor body (child
  of the world, stand-in mass, at the origin) with a slide joint ``<act>_qm`` whose axis is normal
  to gravity (so gravity does no work on it), ``armature`` = M_m (reflected motor inertia) and
  ``damping`` = D_m; a fixed tendon ``<act>_spring`` with length q_m - theta_a (coefficients +1 on
  the motor joint and -1 on the actuated joint), ``stiffness`` K and rest length 0 gives
  u = K (q_m - theta_a) on the actuated joint and -u on the motor. The ``<motor>`` actuators then
  act on the motor joints (their control is tau), not on the leg joints. Equations reproduced:
  M_m d2q_m + D_m dq_m + u = tau, u = K (q_m - theta_a) (docs/theory.md section 8); the motor body's
  stand-in mass adds 1e-9 kg to M_m.
- Contacts off, gravity the model's, no joint limits (seapkm checks its stroke limits itself).
  Light visual geoms (no mass, no collision) are added for viewing only.

Naming (used by `mujoco_state` and the tests): limb ``<name>`` has bodies ``<name>_b<k>`` (k the
seapkm index of the body, the last of a merged group), joints ``<name>_j<k>`` (k = seapkm joint
index), equality ``<name>_closure``, sites ``<name>_S_limb`` / ``<name>_S_platform`` at the closure
point; actuator i has the stem ``<act>`` = `actuator_labels` (the limb name, or ``<name>_j<k>`` for a
limb with several actuators): motor ``<act>_u`` (or ``<act>_tau``, joint ``<act>_qm``, tendon
``<act>_spring``, body ``<act>_motor`` with SEA); the platform body is ``platform`` with the free
joint ``platform_free`` (or, without a platform body, the site ``platform``).

MuJoCo's free-joint coordinates: qpos = (position, quaternion w x y z) of the body frame, qvel =
(linear velocity of the body origin in world coordinates, angular velocity in body coordinates).
`mujoco_state` converts seapkm's body-fixed platform twist V_p = (omega; v) and its derivative
accordingly: qvel = (R v, omega), qacc = (R (dv + omega x v), domega).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from seapkm.pkm import Pkm

__all__ = ["to_mjcf", "export_mjcf", "closure_kinds", "closure_plan", "actuator_labels", "mujoco_state",
           "platform_qpos"]

_EPS_POINT = 1e-9  # m: joint points that coincide
_MIN_AXIS_SV = 1e-6  # the dropped axes at a closure point must be independent (smallest singular value)
_RANK_TOL = 1e-9  # relative: rank of the home constraint matrices (mobility check)


def _f(x) -> str:
    return repr(float(x))  # shortest text that reads back to the same double


def _vec(v) -> str:
    return " ".join(_f(x) for x in np.asarray(v, float).ravel())


def _quat_from_matrix(R) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    R = np.asarray(R, float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def platform_qpos(pose) -> np.ndarray:
    """(7,) MuJoCo free-joint qpos (x, y, z, qw, qx, qy, qz) of a (4, 4) platform pose."""
    pose = np.asarray(pose, float)
    return np.concatenate([pose[:3, 3], _quat_from_matrix(pose[:3, :3])])


def _fullinertia(I) -> str:
    I = np.asarray(I, float)
    return _vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])


def _is_massless(body) -> bool:
    """No mass and no rotational inertia: the body contributes nothing to the dynamics."""
    inertia = np.asarray(body.get("inertia", np.zeros((3, 3))), float)
    return float(body.get("mass", 0.0)) == 0.0 and not np.any(inertia)


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _screws(joints) -> np.ndarray:
    """(6, n) joint screws at home, world coordinates (omega; v at the world origin)."""
    Y = np.zeros((6, len(joints)))
    for k, j in enumerate(joints):
        e = np.asarray(j["axis"], float)
        e = e / np.linalg.norm(e)
        if j["type"] == "revolute":
            Y[:3, k] = e
            Y[3:, k] = np.cross(np.asarray(j["point"], float), e)
        else:
            Y[3:, k] = e
    return Y


def _point_rows(c) -> np.ndarray:
    """(3, 6): a twist (omega; v_origin) -> the velocity of the point c."""
    return np.hstack([-_skew(np.asarray(c, float)), np.eye(3)])


def _rank(A) -> int:
    if A.size == 0:
        return 0
    s = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(s > _RANK_TOL * max(1.0, float(s[0]))))


def _actuated_joints(model: Pkm, l: int) -> list[int]:
    return [k for m, k in model.actuators if m == l]


def actuator_labels(model: Pkm) -> list[str]:
    """Name stem of each actuator in the MJCF: the limb name (a limb with one actuator, e.g. every
    hexapod leg) or ``<limb>_j<k>`` (a limb with several)."""
    per_limb = [len(_actuated_joints(model, l)) for l in range(model.n_limbs)]
    return [model.limb_names[l] if per_limb[l] == 1 else f"{model.limb_names[l]}_j{k}" for l, k in model.actuators]


def _tail_candidates(model: Pkm, l: int, need_massless_last: bool) -> list[int]:
    """Numbers m (largest first) of trailing revolute joints of limb l through one point, with
    independent axes, none actuated, the bodies between them massless: replaceable by a connect."""
    limb = model.spec["limbs"][l]
    joints, bodies = limb["joints"], limb["bodies"]
    n = len(joints)
    acts = _actuated_joints(model, l)
    out = []
    for m in (3, 2, 1):
        if m > n or any(k >= n - m for k in acts):
            continue
        tail = joints[n - m:]
        if not all(j["type"] == "revolute" for j in tail):
            continue
        pts = np.array([j["point"] for j in tail], float)
        if np.max(np.linalg.norm(pts - pts[0], axis=1)) > _EPS_POINT * max(1.0, np.linalg.norm(pts[0])):
            continue
        axes = np.array([np.asarray(j["axis"], float) / np.linalg.norm(j["axis"]) for j in tail])
        if np.linalg.svd(axes, compute_uv=False)[-1] <= _MIN_AXIS_SV:
            continue
        if not all(_is_massless(b) for b in bodies[n - m:n - 1]):
            continue
        if need_massless_last and not _is_massless(bodies[n - 1]):
            continue
        out.append(m)
    return out


def _constraint_matrix(model: Pkm, keep, kinds, platform: bool) -> np.ndarray:
    """Home velocity constraints of an export: columns the kept joints of every limb (+ 6 platform
    twist columns), rows per closure (weld: 6 relative-twist rows; connect: 3 point rows). Without
    a platform body, limb l >= 1 closes on limb 0's last kept body."""
    L = model.n_limbs
    Ys = [_screws(model.spec["limbs"][l]["joints"][:keep[l]]) for l in range(L)]
    offs = np.cumsum([0] + [keep[l] for l in range(L)])
    ncol = int(offs[-1]) + (6 if platform else 0)
    rows = []
    for l in range(L):
        if not platform and l == 0:
            continue
        T = np.zeros((6, ncol))
        T[:, offs[l]:offs[l + 1]] = Ys[l]
        if platform:
            T[:, offs[-1]:] = -np.eye(6)
        else:
            T[:, offs[0]:offs[1]] -= Ys[0]
        if kinds[l] == "connect":
            c = model.spec["limbs"][l]["joints"][-1]["point"]
            rows.append(_point_rows(c) @ T)
        else:
            rows.append(T)
    return np.vstack(rows) if rows else np.zeros((0, ncol))


def _nullity(A) -> int:
    return A.shape[1] - _rank(A)


def closure_plan(model: Pkm, closure: str = "auto") -> dict:
    """How `to_mjcf` closes the loops: {'platform_body': bool, 'kinds': per limb 'connect' or
    'weld', 'keep': per limb the number of exported joints} (construction: module docstring)."""
    if closure not in ("auto", "weld"):
        raise ValueError(f"closure: expected 'auto' or 'weld', got {closure!r}")
    L = model.n_limbs
    n = model.limb_joint_counts
    weld = {"platform_body": True, "kinds": ["weld"] * L, "keep": list(n)}
    if closure == "weld":
        return weld
    exact = _constraint_matrix(model, n, ["weld"] * L, True)
    p = model.spec["platform"]
    if float(p["mass"]) == 0.0 and not np.any(np.asarray(p.get("inertia", np.zeros((3, 3))), float)):
        # massless platform: no body for it if every limb can end in a connect at one common point
        cands = [_tail_candidates(model, l, need_massless_last=True) for l in range(L)]
        centres = np.array([model.spec["limbs"][l]["joints"][-1]["point"] for l in range(L)], float)
        one_point = np.max(np.linalg.norm(centres - centres[0], axis=1)) <= _EPS_POINT * max(1.0, np.linalg.norm(centres[0]))
        if all(cands) and one_point:
            keep = [n[l] - cands[l][0] for l in range(L)]
            if min(keep) >= 1:
                trial = _constraint_matrix(model, keep, ["connect"] * L, False)
                # the exact mechanism's motions seen in the kept joints (the platform's free
                # rotations move no mass and disappear with the platform body)
                Vt = np.linalg.svd(exact)[2]
                null = Vt[_rank(exact):].T
                cols = np.concatenate([np.arange(sum(n[:l]), sum(n[:l]) + keep[l]) for l in range(L)])
                if _nullity(trial) == _rank(null[cols]):
                    return {"platform_body": False, "kinds": ["connect"] * L, "keep": keep}
    target = _nullity(exact)
    kinds, keep = ["weld"] * L, list(n)
    for l in range(L):
        for m in _tail_candidates(model, l, need_massless_last=False):
            k2, kp2 = list(kinds), list(keep)
            k2[l], kp2[l] = "connect", n[l] - m
            if _nullity(_constraint_matrix(model, kp2, k2, True)) == target:
                kinds, keep = k2, kp2
                break
    return {"platform_body": True, "kinds": kinds, "keep": keep}


def closure_kinds(model: Pkm) -> list[str]:
    """Per limb, 'connect' (trailing revolutes through one point replaced by a ball constraint) or 'weld'."""
    return closure_plan(model)["kinds"]


def _to_platform_frame(body, home):
    """Mass properties of a world-at-home body in the platform frame: (m, com, inertia about COM)."""
    R, r = home[:3, :3], home[:3, 3]
    m = float(body["mass"])
    c = R.T @ (np.asarray(body.get("com", r), float) - r)
    I = R.T @ np.asarray(body.get("inertia", np.zeros((3, 3))), float) @ R
    return m, c, I


def _combine(parts):
    """Composite (m, com, inertia about the composite COM) of (m, com, inertia about own COM) parts."""
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m if m > 0.0 else parts[0][1]
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = ci - c
        I += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


def _physical(m, I) -> bool:
    """Positive mass and an inertia MuJoCo accepts (positive definite, triangle inequality)."""
    if m <= 0.0:
        return False
    ev = np.linalg.eigvalsh(0.5 * (I + I.T))
    return ev[0] > 0.0 and ev[0] + ev[1] >= ev[2] * (1.0 + 1e-12)


def to_mjcf(model: Pkm, *, sea: bool = False, timestep: float = 2.5e-4, integrator: str = "RK4",
            solref=None, solimp=(0.9999, 0.9999, 0.001, 0.5, 2.0), closure: str = "auto",
            massless_mass: float = 1e-9, massless_inertia: float = 1e-12, visual: bool = True) -> str:
    """MJCF XML text of the model (construction: module docstring).

    closure: 'auto' (a connect where a limb's trailing revolutes through one point with massless
    bodies between them can be replaced by a ball constraint without changing the mechanism's
    mobility, a weld otherwise; no platform body for a massless platform closed by connects at one
    point) or 'weld' (every limb exported joint by joint and welded to a platform body). solref /
    solimp apply to the closure constraints (MuJoCo's soft-constraint parameters). The default
    solref (2 * timestep, 1) is the stiffest time constant MuJoCo accepts (it clamps smaller ones)
    and the default solimp (0.9999, 0.9999, ...) makes the constraints nearly hard: the constraint
    drift then stays near the integration-error level (a fixed 0.002 s time constant gave 30x
    larger tracking errors with the SEA export; measured in tests/python/test_mujoco_*.py).
    massless_mass, massless_inertia: MuJoCo's stand-in for a moving body without mass (module
    docstring says where one remains). closure='weld' on a massless platform (the five-bar) welds
    the limbs to a stand-in platform body: right for the equations of motion, but the soft welds on
    stand-in bodies make a poor forward simulation (use 'auto').
    """
    if solref is None:
        solref = (2.0 * timestep, 1.0)
    plan = closure_plan(model, closure)
    if massless_mass <= 0 or massless_inertia <= 0:
        raise ValueError("massless_mass, massless_inertia: expected positive values (MuJoCo needs mass)")
    spec = model.spec
    home = model.platform_home
    kinds, keep, has_platform = plan["kinds"], plan["keep"], plan["platform_body"]
    g = np.asarray(model.gravity, float)
    labels = actuator_labels(model)

    root = ET.Element("mujoco", model=str(model.name))
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    opt = ET.SubElement(root, "option", timestep=_f(timestep), integrator=integrator, gravity=_vec(g))
    ET.SubElement(opt, "flag", contact="disable")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", contype="0", conaffinity="0", mass="0", rgba="0.6 0.6 0.7 1")
    ET.SubElement(default, "joint", limited="false", damping="0", armature="0")
    ET.SubElement(default, "equality", solref=_vec(solref), solimp=_vec(solimp))
    world = ET.SubElement(root, "worldbody")

    def inertial(parent, mass, com, I):
        # MuJoCo needs positive mass and inertia on moving bodies: floor them at the tiny values
        m = float(mass) if float(mass) > 0.0 else massless_mass
        I = np.zeros((3, 3)) if I is None else np.asarray(I, float)
        if np.min(np.linalg.eigvalsh(0.5 * (I + I.T))) < massless_inertia:
            I = I + massless_inertia * np.eye(3)
        ET.SubElement(parent, "inertial", pos=_vec(com), mass=_f(m), fullinertia=_fullinertia(I))

    R_h, r_h = home[:3, :3], home[:3, 3]
    platform_parts = [(float(spec["platform"]["mass"]), np.asarray(spec["platform"].get("com", [0, 0, 0]), float),
                      np.asarray(spec["platform"].get("inertia", np.zeros((3, 3))), float))]
    for l, limb in enumerate(spec["limbs"]):
        last = limb["bodies"][-1]
        if kinds[l] == "connect" and has_platform and not _is_massless(last):
            platform_parts.append(_to_platform_frame(last, home))  # moves rigidly with the platform
    m_p, c_p, I_p = _combine(platform_parts)
    # limbs welded to the platform through a massless last body: that body moves rigidly with the
    # platform, so it gets an equal share of the platform's inertia (exact for the rigid weld)
    # rather than a tiny stand-in (MuJoCo's constraint softness scales with the inverse inertia of
    # the bodies: a weld on a 1e-12 kg m^2 body lets the platform turn by ~0.5 rad on the Delta)
    shared = [l for l in range(model.n_limbs) if has_platform and kinds[l] == "weld"
              and _is_massless(spec["limbs"][l]["bodies"][-1])]
    share = 1.0 / (len(shared) + 1) if shared and _physical(m_p, I_p) else 0.0
    share_world = (share * m_p, R_h @ c_p + r_h, share * (R_h @ I_p @ R_h.T))
    closures = []  # (kind, limb name, last kept body name, closure point world at home)
    tips = []  # per limb: name of the last exported body ("world" when none)
    for l, limb in enumerate(spec["limbs"]):
        name = model.limb_names[l]
        joints, bodies = limb["joints"], limb["bodies"]
        n = len(joints)
        parent = world
        prev_point = None
        group = []
        for k in range(keep[l]):
            group.append(k)
            if _is_massless(bodies[k]) and k < keep[l] - 1:
                continue  # a massless body between joints: its joints go on the next body (exact)
            b = bodies[k]
            body = ET.SubElement(parent, "body", name=f"{name}_b{k}", pos="0 0 0")
            point = None
            for kj in group:
                j = joints[kj]
                axis = np.asarray(j["axis"], float)
                axis = axis / np.linalg.norm(axis)
                if j["type"] == "revolute":
                    point = np.asarray(j["point"], float)
                    ET.SubElement(body, "joint", name=f"{name}_j{kj}", type="hinge", pos=_vec(point), axis=_vec(axis))
                    prev_point = point
                else:
                    point = prev_point if prev_point is not None else np.zeros(3)
                    ET.SubElement(body, "joint", name=f"{name}_j{kj}", type="slide", pos=_vec(point), axis=_vec(axis))
            group = []
            if k == n - 1 and share > 0.0 and l in shared:
                inertial(body, *share_world)
            else:
                inertial(body, b.get("mass", 0.0), b.get("com", point), b.get("inertia"))
            parent = body
        tip = parent.get("name") if parent is not world else "world"
        tips.append(tip)
        centre = np.asarray(joints[n - 1].get("point", r_h), float)
        if visual and parent is not world:
            points = [np.asarray(j["point"], float) for j in joints[:keep[l]] if j.get("point") is not None]
            base = points[0] if points else centre
            if np.linalg.norm(base - centre) > 1e-6:
                ET.SubElement(parent, "geom", type="capsule", size="0.008", fromto=_vec(np.concatenate([base, centre])))
        if has_platform or l > 0:
            ET.SubElement(parent, "site", name=f"{name}_S_limb", pos=_vec(centre), size="0.01")
            closures.append((kinds[l], name, tip, centre))
        else:
            # no platform body: limb 0's tip carries the platform point, the other limbs close on it
            ET.SubElement(parent, "site", name="platform", pos=_vec(r_h), quat=_vec(_quat_from_matrix(R_h)),
                          size="0.012")
            for m in range(1, model.n_limbs):
                ET.SubElement(parent, "site", name=f"{model.limb_names[m]}_S_platform", pos=_vec(centre), size="0.012")

    if has_platform:
        pbody = ET.SubElement(world, "body", name="platform", pos=_vec(r_h), quat=_vec(_quat_from_matrix(R_h)))
        ET.SubElement(pbody, "freejoint", name="platform_free")
        keep_share = 1.0 - share * len(shared)
        inertial(pbody, keep_share * m_p, c_p, keep_share * I_p)
        for kind, name, _, centre in closures:
            ET.SubElement(pbody, "site", name=f"{name}_S_platform", pos=_vec(R_h.T @ (centre - r_h)), size="0.012")
        if visual:
            pts = np.array([R_h.T @ (c[3] - r_h) for c in closures])
            radius = float(np.max(np.linalg.norm(pts[:, :2], axis=1))) if len(pts) else 0.1
            ET.SubElement(pbody, "geom", type="cylinder", size=f"{_f(max(radius, 0.02))} 0.005",
                          pos=_vec([0, 0, float(np.mean(pts[:, 2])) if len(pts) else 0.0]), rgba="0.8 0.5 0.3 0.6")

    if sea:
        motor_axis = _normal_to(g)
        for i, label in enumerate(labels):
            mb = ET.SubElement(world, "body", name=f"{label}_motor", pos="0 0 0")
            ET.SubElement(mb, "joint", name=f"{label}_qm", type="slide", axis=_vec(motor_axis),
                          armature=_f(model.motor_inertia[i]), damping=_f(model.motor_damping[i]))
            inertial(mb, 0.0, np.zeros(3), None)

    if closures:
        eq = ET.SubElement(root, "equality")
        body2 = "platform" if has_platform else tips[0]
        for kind, name, body1, centre in closures:
            if kind == "connect":
                ET.SubElement(eq, "connect", name=f"{name}_closure", body1=body1, body2=body2, anchor=_vec(centre))
            else:
                ET.SubElement(eq, "weld", name=f"{name}_closure", body1=body1, body2=body2)

    if sea:
        tendon = ET.SubElement(root, "tendon")
        for i, label in enumerate(labels):
            l, k = model.actuators[i]
            t = ET.SubElement(tendon, "fixed", name=f"{label}_spring", stiffness=_f(model.stiffness[i]),
                              springlength="0 0", damping="0")
            ET.SubElement(t, "joint", joint=f"{label}_qm", coef="1")
            ET.SubElement(t, "joint", joint=f"{model.limb_names[l]}_j{k}", coef="-1")

    act = ET.SubElement(root, "actuator")
    for i, label in enumerate(labels):
        l, k = model.actuators[i]
        if sea:
            ET.SubElement(act, "motor", name=f"{label}_tau", joint=f"{label}_qm", gear="1")
        else:
            ET.SubElement(act, "motor", name=f"{label}_u", joint=f"{model.limb_names[l]}_j{k}", gear="1")

    ET.indent(root)
    header = (f"<!-- MJCF export of seapkm model {model.name!r} by seapkm.mjcf.to_mjcf "
              f"(closures: {', '.join(kinds)}{'' if has_platform else ', no platform body'}; sea={sea}) -->\n")
    return header + ET.tostring(root, encoding="unicode") + "\n"


def _normal_to(g) -> np.ndarray:
    """A unit vector normal to g (any unit vector if g = 0)."""
    g = np.asarray(g, float)
    if np.linalg.norm(g) == 0.0:
        return np.array([1.0, 0.0, 0.0])
    e = np.eye(3)[int(np.argmin(np.abs(g)))]
    v = np.cross(g, e)
    return v / np.linalg.norm(v)


def export_mjcf(model: Pkm, path: str, **kwargs) -> None:
    """Write `to_mjcf(model, **kwargs)` to path, whole or not at all."""
    from seapkm.io_utils import atomic_write_text

    atomic_write_text(path, to_mjcf(model, **kwargs))


def mujoco_state(mj_model, model: Pkm, q, dq, pose, twist, d2q=None, dtwist=None, qm=None, dqm=None, d2qm=None):
    """MuJoCo (qpos, qvel, qacc) of a seapkm state, for a model compiled from `to_mjcf`.

    q, dq, d2q: (L, 6) limb joint values and derivatives (Results.q[i] ...; rows beyond a limb's
    joints ignored); pose (4, 4) platform pose; twist, dtwist: (6,) body-fixed V_p = (omega; v) and
    dV_p (without gravity); qm, dqm, d2qm: (n_a,) motor coordinates and derivatives (SEA export
    only; d2qm enters qacc). Joints not in the MuJoCo model (those replaced by connect constraints)
    and the platform (absent for a massless platform closed at one point) are skipped. qacc is None
    without d2q/dtwist.
    """
    import mujoco

    qpos = mj_model.qpos0.copy()
    qvel = np.zeros(mj_model.nv)
    want_acc = d2q is not None and dtwist is not None
    qacc = np.zeros(mj_model.nv) if want_acc else None
    q, dq = np.asarray(q, float), np.asarray(dq, float)
    for l, name in enumerate(model.limb_names):
        for k in range(min(q.shape[1], model.limb_joint_counts[l])):
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_j{k}")
            if jid < 0:
                continue
            qpos[mj_model.jnt_qposadr[jid]] = q[l, k]
            qvel[mj_model.jnt_dofadr[jid]] = dq[l, k]
            if want_acc:
                qacc[mj_model.jnt_dofadr[jid]] = d2q[l, k]
    if qm is not None:
        for i, label in enumerate(actuator_labels(model)):
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{label}_qm")
            qpos[mj_model.jnt_qposadr[jid]] = qm[i]
            if dqm is not None:
                qvel[mj_model.jnt_dofadr[jid]] = dqm[i]
            if want_acc and d2qm is not None:
                qacc[mj_model.jnt_dofadr[jid]] = d2qm[i]
    jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, "platform_free")
    if jid < 0:
        return qpos, qvel, qacc
    a, d = mj_model.jnt_qposadr[jid], mj_model.jnt_dofadr[jid]
    pose = np.asarray(pose, float)
    R = pose[:3, :3]
    w, v = np.asarray(twist[:3], float), np.asarray(twist[3:], float)
    qpos[a:a + 7] = platform_qpos(pose)
    qvel[d:d + 3] = R @ v
    qvel[d + 3:d + 6] = w
    if want_acc:
        dw, dv = np.asarray(dtwist[:3], float), np.asarray(dtwist[3:], float)
        # d/dt (R v) = R (dv + omega x v); the body angular velocity's derivative is domega
        qacc[d:d + 3] = R @ (dv + np.cross(w, v))
        qacc[d + 3:d + 6] = dw
    return qpos, qvel, qacc
