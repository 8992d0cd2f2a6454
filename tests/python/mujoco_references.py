"""Helpers for the MuJoCo cross-checks: random hexapods, MuJoCo's own equations of motion solved for
the actuator forces, and open-loop forward simulation driven by seapkm's forces.

Nothing here calls seapkm's dynamics: MuJoCo gets seapkm's *kinematic* state (joint values, platform
pose and twist and their derivatives) and the model file, and everything dynamic comes from MuJoCo.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

import seapkm
from seapkm.mjcf import actuator_labels, mujoco_state, to_mjcf


def random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def random_body_inertia(rng, mass) -> np.ndarray:
    """Inertia about the COM of a random solid box (so the triangle inequality holds), rotated."""
    a, b, c = rng.uniform(0.05, 0.4, size=3)
    I = mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    R = random_rotation(rng)
    return R @ I @ R.T


def random_hexapod(seed: int, **overrides) -> seapkm.Pkm:
    """A seeded random 6-UPS platform with a tilted home orientation and off-centre platform COM."""
    rng = np.random.default_rng(seed)
    base, plat = seapkm.hexapod_anchor_angles(rng.uniform(8, 25), rng.uniform(8, 25), rng.uniform(0, 120))
    platform_mass = rng.uniform(3, 20)
    kwargs = dict(
        base_radius=rng.uniform(0.25, 0.5), base_angles=base,
        platform_radius=rng.uniform(0.12, 0.3), platform_angles=plat,
        home_height=rng.uniform(0.35, 0.7),
        platform_rpy=tuple(rng.uniform(-0.2, 0.2, size=3)),
        platform_mass=platform_mass,
        platform_com=tuple(rng.uniform(-0.05, 0.05, size=3)),
        platform_inertia=random_body_inertia(rng, platform_mass),
        cylinder_mass=rng.uniform(0.5, 2.0), rod_mass=rng.uniform(0.2, 1.0),
        ucross_mass=rng.uniform(0.02, 0.1),
        cylinder_com_offset=rng.uniform(0.05, 0.15), rod_com_offset=rng.uniform(0.05, 0.15),
        stiffness=rng.uniform(2e4, 1e5, size=6), motor_inertia=rng.uniform(10, 80, size=6),
        motor_damping=rng.uniform(0, 30, size=6),
        stroke=(-0.3, 0.3),
        name=f"random-hexapod-{seed}",
    )
    kwargs.update(overrides)
    return seapkm.gough_stewart(**kwargs)


def random_sinusoid(seed: int, duration: float = 2.0, rate: float = 100.0) -> seapkm.Sinusoid:
    rng = np.random.default_rng(seed + 1000)
    amplitude = np.concatenate([rng.uniform(0.005, 0.02, size=3), rng.uniform(0.03, 0.1, size=3)])
    return seapkm.Sinusoid(offset=np.zeros(6), amplitude=amplitude, omega=rng.uniform(1.0, 4.0, size=6),
                           phase=rng.uniform(0, 2 * np.pi, size=6), duration=duration, rate=rate)


def compile_mjcf(model: seapkm.Pkm, **kwargs):
    mj_model = mujoco.MjModel.from_xml_string(to_mjcf(model, **kwargs))
    mj_model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE  # efc_J as a dense matrix (same physics)
    return mj_model, mujoco.MjData(mj_model)


def _id(mj_model, kind, name) -> int:
    i = mujoco.mj_name2id(mj_model, kind, name)
    assert i >= 0, f"{name} not in the MuJoCo model"
    return i


def closures(mj_model, model: seapkm.Pkm):
    """(limb name, equality id, site on the limb, site on the platform side) of each closure."""
    out = []
    for name in model.limb_names:
        e = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_EQUALITY, f"{name}_closure")
        if e < 0:
            continue  # the limb carrying the platform point (massless platform, no platform body)
        out.append((name, e, _id(mj_model, mujoco.mjtObj.mjOBJ_SITE, f"{name}_S_limb"),
                    _id(mj_model, mujoco.mjtObj.mjOBJ_SITE, f"{name}_S_platform")))
    return out


def closure_jacobian(mj_model, mj_data, model: seapkm.Pkm) -> np.ndarray:
    """Rows of the loop-closure constraints from mj_jac at each closure point (independent of
    MuJoCo's efc_J): relative linear velocity of the two bodies at the point (connect), plus the
    relative angular velocity (weld)."""
    rows = []
    nv = mj_model.nv
    for _, e, s_limb, s_plat in closures(mj_model, model):
        point = mj_data.site_xpos[s_plat].copy()
        jp1, jr1, jp2, jr2 = (np.zeros((3, nv)) for _ in range(4))
        mujoco.mj_jac(mj_model, mj_data, jp1, jr1, point, int(mj_model.site_bodyid[s_limb]))
        mujoco.mj_jac(mj_model, mj_data, jp2, jr2, point, int(mj_model.site_bodyid[s_plat]))
        rows.append(jp1 - jp2)
        if mj_model.eq_type[e] == mujoco.mjtEq.mjEQ_WELD:
            rows.append(jr1 - jr2)
    return np.vstack(rows) if rows else np.zeros((0, nv))


def equality_jacobian(mj_model, mj_data) -> np.ndarray:
    """MuJoCo's own constraint Jacobian of the equality rows (efc_J after mj_forward; dense)."""
    rows = mj_data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    return np.asarray(mj_data.efc_J).reshape(mj_data.nefc, mj_model.nv)[rows]


def null_space(J, tol=1e-10):
    """Orthonormal basis (nv, nv - rank) of the velocities the constraints J allow, and the rank."""
    nv = J.shape[1]
    if J.shape[0] == 0:
        return np.eye(nv), 0
    _, s, Vt = np.linalg.svd(J)
    rank = int(np.sum(s > tol * max(1.0, s[0])))
    return Vt[rank:].T, rank


def actuation_matrix(mj_model, model: seapkm.Pkm, sea=False) -> np.ndarray:
    """(nv, n_a) generalized force direction of each actuator (gear 1 motors on one dof each)."""
    B = np.zeros((mj_model.nv, model.n_actuators))
    for i in range(model.n_actuators):
        a = _id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{actuator_labels(model)[i]}_{'tau' if sea else 'u'}")
        B[mj_model.jnt_dofadr[mj_model.actuator_trnid[a, 0]], i] = 1.0
    return B


def closure_gaps(mj_model, mj_data, model: seapkm.Pkm):
    """Largest position, velocity and acceleration mismatch of the paired closure sites (world).

    Needs mj_forward (positions, velocities) and mj_rnePostConstraint with the wanted qacc."""
    gp = gv = ga = 0.0
    for _, _, s1, s2 in closures(mj_model, model):
        gp = max(gp, float(np.abs(mj_data.site_xpos[s1] - mj_data.site_xpos[s2]).max()))
        v1, v2, a1, a2 = (np.zeros(6) for _ in range(4))
        mujoco.mj_objectVelocity(mj_model, mj_data, mujoco.mjtObj.mjOBJ_SITE, s1, v1, 0)
        mujoco.mj_objectVelocity(mj_model, mj_data, mujoco.mjtObj.mjOBJ_SITE, s2, v2, 0)
        mujoco.mj_objectAcceleration(mj_model, mj_data, mujoco.mjtObj.mjOBJ_SITE, s1, a1, 0)
        mujoco.mj_objectAcceleration(mj_model, mj_data, mujoco.mjtObj.mjOBJ_SITE, s2, a2, 0)
        gv = max(gv, float(np.abs(v1[3:] - v2[3:]).max()))
        ga = max(ga, float(np.abs(a1[3:] - a2[3:]).max()))
    return gp, gv, ga


def mujoco_inverse_forces(model: seapkm.Pkm, res, i: int, mj_model, mj_data, *, sea=False, u_seapkm=None,
                          weights=None):
    """Actuator forces from MuJoCo's equations of motion at seapkm's state of sample i.

    Sets qpos, qvel (and qacc) from seapkm's kinematics, takes M (mj_fullM), the bias qfrc_bias
    (Coriolis, centrifugal, gravity), the passive forces and the closure Jacobian J (efc_J of the
    equality constraints) from MuJoCo, and solves
        M qacc + bias - qfrc_passive = B u + J^T lambda
    for u: with Z an orthonormal basis of null(J) (the motions the closed loops allow; J may have
    redundant rows, e.g. a planar mechanism's out-of-plane rows), Z^T B u = Z^T rhs is MuJoCo's
    version of J_IK^T u = b, solved for the (weighted, Sum w_i u_i^2) minimum-norm u (the unique u
    when n_a equals the mobility). With sea=True the actuators are the motor joints and u is the
    motor torque tau (the tendon springs are passive). u_seapkm: seapkm's forces, whose residual
    in these equations is reported. Returns (u, info dict: residuals relative to max|rhs|, the
    mobility, closure gaps, ...).
    """
    kw = dict(qm=res.qm[i], dqm=res.dqm[i], d2qm=res.d2qm[i]) if sea else {}
    qpos, qvel, qacc = mujoco_state(mj_model, model, res.q[i], res.dq[i], res.platform_pose[i],
                                    res.platform_twist[i, 0], res.d2q[i], res.platform_twist[i, 1], **kw)
    mj_data.qpos[:] = qpos
    mj_data.qvel[:] = qvel
    mj_data.ctrl[:] = 0.0
    mujoco.mj_forward(mj_model, mj_data)
    M = np.zeros((mj_model.nv, mj_model.nv))
    mujoco.mj_fullM(mj_model, mj_data, M)
    rhs = M @ qacc + mj_data.qfrc_bias - mj_data.qfrc_passive
    J = equality_jacobian(mj_model, mj_data)
    J_jac = closure_jacobian(mj_model, mj_data, model)
    # the same left-hand side by MuJoCo's recursive Newton-Euler (independent of M and bias)
    mj_data.qacc[:] = qacc
    rne = np.zeros(mj_model.nv)
    mujoco.mj_rne(mj_model, mj_data, 1, rne)
    mujoco.mj_rnePostConstraint(mj_model, mj_data)
    gaps = closure_gaps(mj_model, mj_data, model)
    Z, rank = null_space(J)
    B = actuation_matrix(mj_model, model, sea)
    C, d = Z.T @ B, Z.T @ rhs
    w = np.ones(model.n_actuators) if weights is None else np.asarray(weights, float)
    s = 1.0 / np.sqrt(w)  # u = s * v with min |v|: the minimum of Sum w_i u_i^2
    v, *_ = np.linalg.lstsq(C * s[None, :], d, rcond=None)
    u = s * v
    scale = max(float(np.abs(rhs).max()), 1.0)

    def full_residual(uu):  # best lambda for these forces, then what is left of the equations
        lam, *_ = np.linalg.lstsq(J.T, rhs - B @ uu, rcond=None) if J.shape[0] else (np.zeros(0),)
        return float(np.abs(B @ uu + J.T @ lam - rhs).max()) / scale

    _, rank_jac = null_space(J_jac)
    pos, R = platform_frame(mj_model, mj_data)
    P = res.platform_pose[i]
    info = {
        "residual": full_residual(u),
        "reduced_residual": float(np.abs(C @ u - d).max()) / scale,
        # (mj_rne leaves out the joints' armature, i.e. the SEA motors' M_m: added here)
        "rne_vs_M": float(np.abs(rne + mj_model.dof_armature * qacc - mj_data.qfrc_passive - rhs).max()) / scale,
        "mobility": mj_model.nv - rank,
        "constraint_rows": J.shape[0],
        "constraint_rank": rank,
        # efc_J and the mj_jac closure rows allow the same motions
        "efc_vs_mj_jac": float(np.abs(J_jac @ Z).max()) if J.shape[0] else 0.0,
        "rank_mj_jac": rank_jac,
        "cond": float(np.linalg.cond(C)),
        "gap_pos": gaps[0], "gap_vel": gaps[1], "gap_acc": gaps[2],
        # MuJoCo's platform (body, or the site of a massless one) where seapkm's is
        "platform_gap": max(float(np.abs(pos - P[:3, 3]).max()),
                            0.0 if R is None else float(np.abs(R - P[:3, :3]).max())),
    }
    if u_seapkm is not None:
        info["seapkm_residual"] = full_residual(np.asarray(u_seapkm, float))
        info["seapkm_reduced_residual"] = float(np.abs(C @ u_seapkm - d).max()) / scale
    return u, info


def rotation_angle(R_a, R_b) -> float:
    """Angle of R_a^T R_b (rad), by atan2 (arccos of the trace loses accuracy below ~1e-7 rad)."""
    R = R_a.T @ R_b
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(s, 0.5 * (np.trace(R) - 1.0)))


def platform_frame(mj_model, mj_data):
    """Current platform position (3,) and rotation (3, 3) in MuJoCo: the platform body's, or for an
    export without one (massless platform) the position of the 'platform' site and None (that
    platform's orientation is free and meaningless)."""
    body = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "platform")
    if body >= 0:
        return mj_data.xpos[body].copy(), mj_data.xmat[body].reshape(3, 3).copy()
    site = _id(mj_model, mujoco.mjtObj.mjOBJ_SITE, "platform")
    return mj_data.site_xpos[site].copy(), None


def simulate_open_loop(model: seapkm.Pkm, traj, t0: float, horizon: float, dt: float, *, sea=False,
                       scale=None, integrator="RK4", **mjcf_kwargs):
    """MuJoCo (RK4, step dt) from seapkm's state at t0, driven open loop by seapkm's u (or tau with
    sea=True), sampled at the middle of each step (second-order accurate input). scale: (n_a,)
    factors applied to the forces (perturbation). Returns (t, position error (m), orientation error
    (rad; zero without a platform body), seconds of MuJoCo stepping)."""
    n = int(round(horizon / dt))
    t = t0 + np.arange(n + 1) * dt
    ref = seapkm.solve(model, traj, times=t)
    mid = seapkm.solve(model, traj, times=t[:-1] + 0.5 * dt)
    drive = mid.tau if sea else mid.u
    if scale is not None:
        drive = drive * np.asarray(scale, float)[None, :]
    mj_model, mj_data = compile_mjcf(model, sea=sea, timestep=dt, integrator=integrator, **mjcf_kwargs)
    kw = dict(qm=ref.qm[0], dqm=ref.dqm[0]) if sea else {}
    qpos, qvel, _ = mujoco_state(mj_model, model, ref.q[0], ref.dq[0], ref.platform_pose[0],
                                 ref.platform_twist[0, 0], **kw)
    mj_data.qpos[:] = qpos
    mj_data.qvel[:] = qvel
    pos_err = np.zeros(n + 1)
    rot_err = np.zeros(n + 1)
    start = time.perf_counter()
    for k in range(n):
        mj_data.ctrl[:] = drive[k]
        mujoco.mj_step(mj_model, mj_data)
        mujoco.mj_kinematics(mj_model, mj_data)  # body poses of the new state (mj_step leaves the old)
        P = ref.platform_pose[k + 1]
        pos, R = platform_frame(mj_model, mj_data)
        pos_err[k + 1] = np.linalg.norm(pos - P[:3, 3])
        if R is not None:
            rot_err[k + 1] = rotation_angle(P[:3, :3], R)
    assert np.all(np.isfinite(mj_data.qpos)), "MuJoCo diverged"
    return t, pos_err, rot_err, time.perf_counter() - start
