"""MJCF (MuJoCo XML) export of a seapkm PKM: the same mechanism for an independent simulator.

Construction (`to_mjcf`):

- **Frames.** seapkm describes every joint and body in world coordinates at home (all joint values
  zero). The export gives every limb body a frame that coincides with the world frame at home
  (nested bodies with ``pos="0 0 0"`` and no rotation), so joint points/axes and body COMs/inertias
  are written exactly as they appear in the model: hinge ``pos`` = joint point, ``axis`` = joint
  axis; ``<inertial pos=COM fullinertia=inertia about the COM>``. MuJoCo hinge/slide coordinates
  are then seapkm's joint values (same sign, zero at home), ``qpos0`` is the home configuration.
- **Platform.** A free body (``<freejoint/>``) whose frame is seapkm's platform frame (``pos`` and
  ``quat`` = home pose), with the platform's mass, COM and inertia in platform coordinates.
- **Loop closure, ``connect`` (used when possible).** In seapkm the frame after a limb's last joint
  *is* the platform frame. When the last three joints of a limb are revolute joints through one
  point (a spherical joint, e.g. the S of a UPS leg) whose first two bodies are massless, the export
  keeps the joints before the S joint (U = two hinges, P = slide) as a body chain and replaces the S
  joint by MuJoCo's ball constraint ``<equality><connect>`` between the last kept body (the rod) and
  the platform at the S centre. The two massless intermediate S bodies transmit only a force through
  the centre, which is exactly what the ball constraint does, so the dynamics are identical; the
  last S body moves rigidly with the platform, so its mass properties (if any) are merged into the
  platform's. Three hinges plus a connect would instead leave a body whose orientation is
  constrained twice (redundant constraint rows), which is why the S hinges are not exported.
- **Loop closure, ``weld`` (general limbs).** Any other limb is exported joint by joint and its
  last body is welded to the platform (``<equality><weld>``, relative pose from the home
  configuration). MuJoCo rejects moving bodies without mass, so massless bodies get
  ``massless_mass`` (default 1e-9 kg) and ``massless_inertia`` (1e-12 kg m^2, isotropic): their
  inertial forces are of order 1e-9 N against actuator forces of tens of N (measured in
  tests/python/test_mujoco_crosscheck.py).
- **Actuation.** A ``<motor>`` with gear 1 and no control limits on each actuated joint: its
  control is seapkm's u (the generalised force of the actuated joint along its axis).
- **SEA (``sea=True``, for the closed-loop simulation).** For each actuator a motor body (child
  of the world, tiny mass, at the origin) with a slide joint ``<limb>_qm`` whose axis is normal to
  gravity (so gravity does no work on it), ``armature`` = M_m (reflected motor inertia) and
  ``damping`` = D_m; a fixed tendon ``<limb>_spring`` with length q_m - theta_a (coefficients +1 on
  the motor joint and -1 on the actuated joint), ``stiffness`` K and rest length 0 gives
  u = K (q_m - theta_a) on the actuated joint and -u on the motor. The ``<motor>`` actuators then
  act on the motor joints (their control is tau), not on the leg joints. Equations reproduced:
  M_m d2q_m + D_m dq_m + u = tau, u = K (q_m - theta_a) (docs/theory.md section 8).
- Contacts off, gravity the model's, no joint limits (seapkm checks its stroke limits itself).
  Light visual geoms (no mass, no collision) are added for viewing only.

Naming (used by `mujoco_state` and the tests): limb ``<name>`` has bodies ``<name>_b<k>``, joints
``<name>_j<k>`` (k = seapkm joint index), actuator ``<name>_u`` (or ``<name>_tau`` with SEA), sites
``<name>_S_limb`` / ``<name>_S_platform`` at the closure point; the platform body is ``platform``
with the free joint ``platform_free``.

MuJoCo's free-joint coordinates: qpos = (position, quaternion w x y z) of the body frame, qvel =
(linear velocity of the body origin in world coordinates, angular velocity in body coordinates).
`mujoco_state` converts seapkm's body-fixed platform twist V_p = (omega; v) and its derivative
accordingly: qvel = (R v, omega), qacc = (R (dv + omega x v), domega).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from seapkm.pkm import Pkm

__all__ = ["to_mjcf", "export_mjcf", "closure_kinds", "mujoco_state", "platform_qpos"]

_EPS_POINT = 1e-9  # m: S joint points that coincide
_MIN_AXIS_DET = 1e-6  # S joint axes must span R^3 for the ball constraint to be equivalent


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


def closure_kinds(model: Pkm) -> list[str]:
    """Per limb, 'connect' (spherical last joint, replaced by a ball constraint) or 'weld'."""
    out = []
    for l, limb in enumerate(model.spec["limbs"]):
        joints, bodies = limb["joints"], limb["bodies"]
        n = len(joints)
        kind = "weld"
        if n >= 4 and model.actuated[l] < n - 3:
            S = joints[n - 3:]
            if all(j["type"] == "revolute" for j in S):
                pts = np.array([j["point"] for j in S], float)
                axes = np.array([np.asarray(j["axis"], float) / np.linalg.norm(j["axis"]) for j in S])
                same_point = np.max(np.linalg.norm(pts - pts[0], axis=1)) <= _EPS_POINT * max(1.0, np.linalg.norm(pts[0]))
                spans = abs(np.linalg.det(axes)) > _MIN_AXIS_DET
                if same_point and spans and _is_massless(bodies[n - 3]) and _is_massless(bodies[n - 2]):
                    kind = "connect"
        out.append(kind)
    return out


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


def to_mjcf(model: Pkm, *, sea: bool = False, timestep: float = 2.5e-4, integrator: str = "RK4",
            solref=None, solimp=(0.9999, 0.9999, 0.001, 0.5, 2.0), closure: str = "auto",
            massless_mass: float = 1e-9, massless_inertia: float = 1e-12, visual: bool = True) -> str:
    """MJCF XML text of the model (construction: module docstring).

    closure: 'auto' (connect where the limb ends in a spherical joint with massless intermediate
    bodies, weld otherwise) or 'weld' (every limb exported joint by joint and welded). solref /
    solimp apply to the closure constraints (MuJoCo's soft-constraint parameters). The default
    solref (2 * timestep, 1) is the stiffest time constant MuJoCo accepts (it clamps smaller ones)
    and the default solimp (0.9999, 0.9999, ...) makes the constraints nearly hard: the constraint
    drift then stays near the integration-error level (a fixed 0.002 s time constant gave 30x
    larger tracking errors with the SEA export; measured in tests/python/test_mujoco_*.py).
    """
    if solref is None:
        solref = (2.0 * timestep, 1.0)
    if closure not in ("auto", "weld"):
        raise ValueError(f"closure: expected 'auto' or 'weld', got {closure!r}")
    if massless_mass <= 0 or massless_inertia <= 0:
        raise ValueError("massless_mass, massless_inertia: expected positive values (MuJoCo needs mass)")
    spec = model.spec
    home = model.platform_home
    kinds = closure_kinds(model) if closure == "auto" else ["weld"] * model.n_limbs
    g = np.asarray(model.gravity, float)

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

    platform_parts = [(float(spec["platform"]["mass"]), np.asarray(spec["platform"].get("com", [0, 0, 0]), float),
                      np.asarray(spec["platform"].get("inertia", np.zeros((3, 3))), float))]
    closures = []  # (kind, limb name, last kept body name, closure point world at home)
    for l, limb in enumerate(spec["limbs"]):
        name = model.limb_names[l]
        joints, bodies = limb["joints"], limb["bodies"]
        n = len(joints)
        keep = n - 3 if kinds[l] == "connect" else n
        parent = world
        prev_point = None
        for k in range(keep):
            j, b = joints[k], bodies[k]
            body = ET.SubElement(parent, "body", name=f"{name}_b{k}", pos="0 0 0")
            axis = np.asarray(j["axis"], float)
            axis = axis / np.linalg.norm(axis)
            if j["type"] == "revolute":
                point = np.asarray(j["point"], float)
                ET.SubElement(body, "joint", name=f"{name}_j{k}", type="hinge", pos=_vec(point), axis=_vec(axis))
                prev_point = point
            else:
                point = prev_point if prev_point is not None else np.zeros(3)
                ET.SubElement(body, "joint", name=f"{name}_j{k}", type="slide", pos=_vec(point), axis=_vec(axis))
            inertial(body, b.get("mass", 0.0), b.get("com", point), b.get("inertia"))
            parent = body
        if kinds[l] == "connect":
            centre = np.asarray(joints[n - 1]["point"], float)
            if not _is_massless(bodies[n - 1]):
                platform_parts.append(_to_platform_frame(bodies[n - 1], home))
        else:
            centre = np.asarray(joints[n - 1].get("point", home[:3, 3]), float)
        if visual and parent is not world:
            base = np.asarray(joints[0].get("point", centre), float)
            ET.SubElement(parent, "geom", type="capsule", size="0.008", fromto=_vec(np.concatenate([base, centre])))
        ET.SubElement(parent, "site", name=f"{name}_S_limb", pos=_vec(centre), size="0.01")
        closures.append((kinds[l], name, f"{name}_b{keep - 1}", centre))

    pbody = ET.SubElement(world, "body", name="platform", pos=_vec(home[:3, 3]), quat=_vec(_quat_from_matrix(home[:3, :3])))
    ET.SubElement(pbody, "freejoint", name="platform_free")
    m_p, c_p, I_p = _combine(platform_parts)
    inertial(pbody, m_p, c_p, I_p)
    Rh, rh = home[:3, :3], home[:3, 3]
    for kind, name, _, centre in closures:
        ET.SubElement(pbody, "site", name=f"{name}_S_platform", pos=_vec(Rh.T @ (centre - rh)), size="0.012")
    if visual:
        pts = np.array([Rh.T @ (c[3] - rh) for c in closures])
        radius = float(np.max(np.linalg.norm(pts[:, :2], axis=1))) if len(pts) else 0.1
        ET.SubElement(pbody, "geom", type="cylinder", size=f"{_f(max(radius, 0.02))} 0.005",
                      pos=_vec([0, 0, float(np.mean(pts[:, 2])) if len(pts) else 0.0]), rgba="0.8 0.5 0.3 0.6")

    if sea:
        motor_axis = _normal_to(g)
        for l, name in enumerate(model.limb_names):
            mb = ET.SubElement(world, "body", name=f"{name}_motor", pos="0 0 0")
            ET.SubElement(mb, "joint", name=f"{name}_qm", type="slide", axis=_vec(motor_axis),
                          armature=_f(model.motor_inertia[l]), damping=_f(model.motor_damping[l]))
            inertial(mb, 0.0, np.zeros(3), None)

    eq = ET.SubElement(root, "equality")
    for kind, name, body1, centre in closures:
        if kind == "connect":
            ET.SubElement(eq, "connect", name=f"{name}_closure", body1=body1, body2="platform", anchor=_vec(centre))
        else:
            ET.SubElement(eq, "weld", name=f"{name}_closure", body1=body1, body2="platform")

    if sea:
        tendon = ET.SubElement(root, "tendon")
        for l, name in enumerate(model.limb_names):
            t = ET.SubElement(tendon, "fixed", name=f"{name}_spring", stiffness=_f(model.stiffness[l]),
                              springlength="0 0", damping="0")
            ET.SubElement(t, "joint", joint=f"{name}_qm", coef="1")
            ET.SubElement(t, "joint", joint=f"{name}_j{model.actuated[l]}", coef="-1")

    act = ET.SubElement(root, "actuator")
    for l, name in enumerate(model.limb_names):
        if sea:
            ET.SubElement(act, "motor", name=f"{name}_tau", joint=f"{name}_qm", gear="1")
        else:
            ET.SubElement(act, "motor", name=f"{name}_u", joint=f"{name}_j{model.actuated[l]}", gear="1")

    ET.indent(root)
    header = (f"<!-- MJCF export of seapkm model {model.name!r} by seapkm.mjcf.to_mjcf "
              f"(closures: {', '.join(kinds)}; sea={sea}) -->\n")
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

    q, dq, d2q: (L, 6) limb joint values and derivatives (Results.q[i] ...); pose (4, 4) platform
    pose; twist, dtwist: (6,) body-fixed V_p = (omega; v) and dV_p (without gravity);
    qm, dqm, d2qm: (L,) motor coordinates and derivatives (SEA export only; d2qm enters qacc). Joints not in the MuJoCo model (the
    spherical joints replaced by connect constraints) are skipped. qacc is None without d2q/dtwist.
    """
    import mujoco

    qpos = mj_model.qpos0.copy()
    qvel = np.zeros(mj_model.nv)
    want_acc = d2q is not None and dtwist is not None
    qacc = np.zeros(mj_model.nv) if want_acc else None
    q, dq = np.asarray(q, float), np.asarray(dq, float)
    for l, name in enumerate(model.limb_names):
        for k in range(q.shape[1]):
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_j{k}")
            if jid < 0:
                continue
            qpos[mj_model.jnt_qposadr[jid]] = q[l, k]
            qvel[mj_model.jnt_dofadr[jid]] = dq[l, k]
            if want_acc:
                qacc[mj_model.jnt_dofadr[jid]] = d2q[l, k]
        if qm is not None:
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_qm")
            qpos[mj_model.jnt_qposadr[jid]] = qm[l]
            if dqm is not None:
                qvel[mj_model.jnt_dofadr[jid]] = dqm[l]
            if want_acc and d2qm is not None:
                qacc[mj_model.jnt_dofadr[jid]] = d2qm[l]
    jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, "platform_free")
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
