"""Geometry of the mechanism builders (seapkm.mechanisms) and their shipped examples, numpy only.

For every builder (planar 3-RRR, five-bar, Delta 3-RUU, redundant planar 4-RRR), at home:
(a) joint axes unit, points and attach points consistent with the intended geometry;
(b) every limb's 6 x n screw matrix (world, at home, Y = (e; p x e)) has full column rank;
(c) every task twist lies in every limb's column space;
(d) the intersection of the limbs' column spaces is exactly the span of the task twists (the
    five-bar: plus the rotation about its massless pin);
(e) as many actuators as task coordinates (four for three in the redundant 4-RRR), and with the
    actuated joints locked, the passive joints and the loop closure leave no task motion.
Then along each shipped trajectory: every limb's inverse kinematics by Gauss-Newton on the product
of exponentials converges to ~1e-12, within the joint limits, with well-conditioned Jacobians.

The builders and generator are loaded from their files, so this runs without the compiled core.
"""

from __future__ import annotations

import importlib.util
import math
import os

import numpy as np
import pytest
import yaml
from close_compare import assert_same_structure

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _load(name, *parts):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, *parts))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


mech = _load("_seapkm_mechanisms", "python", "seapkm", "mechanisms.py")
make = _load("_make_mechanisms", "examples", "models", "make_mechanisms.py")

# model file, trajectory file, free platform rotation axes (platform frame) no task coordinate describes
CASES = {
    "planar_3rrr": ("planar_3rrr.yaml", "planar_3rrr_circle.yaml", []),
    "five_bar": ("five_bar.yaml", "five_bar_circle.yaml", [[0.0, 0.0, 1.0]]),
    "delta_3ruu": ("delta_3ruu.yaml", "delta_pick.yaml", []),
    "planar_4rrr_redundant": ("planar_4rrr_redundant.yaml", "planar_4rrr_circle.yaml", []),
}
COORDS = ["x", "y", "z", "a", "b", "c"]
TOL = 1e-9


# --- small screw-theory library ----------------------------------------------------------------------


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def rot(axis, angle):
    k = skew(np.asarray(axis, float))
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def rpy_matrix(rpy):
    return rot([1, 0, 0], rpy[0]) @ rot([0, 1, 0], rpy[1]) @ rot([0, 0, 1], rpy[2])


def rotvec(R):
    """log of a rotation matrix as a rotation vector."""
    c = max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0)))
    th = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-8:
        return 0.5 * w
    return th / (2.0 * math.sin(th)) * w


def screw(j):
    e = np.asarray(j["axis"], float)
    e = e / np.linalg.norm(e)
    if j["type"] == "revolute":
        return np.concatenate([e, np.cross(np.asarray(j["point"], float), e)])
    return np.concatenate([np.zeros(3), e])


def exp_screw(Y, q):
    w, v = Y[:3], Y[3:]
    T = np.eye(4)
    if np.linalg.norm(w) < 1e-12:
        T[:3, 3] = v * q
        return T
    R = rot(w, q)
    T[:3, :3] = R
    # revolute about unit w through p with v = p x w = -w x p: translation (I - R) p
    p = np.cross(w, v)  # the point on the axis closest to the origin
    T[:3, 3] = (np.eye(3) - R) @ p
    return T


def adjoint(T):
    R, r = T[:3, :3], T[:3, 3]
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[3:, :3] = skew(r) @ R
    A[3:, 3:] = R
    return A


def home_pose(model):
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(model["platform"].get("rpy", [0, 0, 0]))
    T[:3, 3] = model["platform"]["position"]
    return T


def limb_fk(model, limb, q):
    """Terminal pose and the 6 x n spatial (world) screw matrix at joint values q."""
    T = np.eye(4)
    cols = []
    for j, qk in zip(limb["joints"], q):
        Y = screw(j)
        cols.append(adjoint(T) @ Y)
        T = T @ exp_screw(Y, qk)
    return T @ home_pose(model), np.column_stack(cols)


def task_of(model):
    return model["platform"].get("task", COORDS)


def task_pose(model, x):
    """Platform pose at task coordinates x (given for the model's task coordinates)."""
    full = dict.fromkeys(COORDS, 0.0)
    full.update(zip(task_of(model), x))
    T = home_pose(model)
    T[:3, 3] = T[:3, 3] + [full["x"], full["y"], full["z"]]
    T[:3, :3] = T[:3, :3] @ rpy_matrix([full["a"], full["b"], full["c"]])
    return T, full


def task_twists(model, x):
    """6 x m world twists of the platform per unit rate of each task coordinate, at task x."""
    T, full = task_pose(model, x)
    R0, p = home_pose(model)[:3, :3], T[:3, 3]
    axes = {
        "a": R0 @ [1.0, 0, 0],
        "b": R0 @ rot([1, 0, 0], full["a"]) @ [0, 1.0, 0],
        "c": R0 @ rot([1, 0, 0], full["a"]) @ rot([0, 1, 0], full["b"]) @ [0, 0, 1.0],
    }
    cols = []
    for name in task_of(model):
        if name in "xyz":
            cols.append(np.concatenate([np.zeros(3), np.eye(3)["xyz".index(name)]]))
        else:
            w = axes[name]
            cols.append(np.concatenate([w, np.cross(p, w)]))
    return np.column_stack(cols)


def free_twists(model, x, free_axes):
    """World twists of the free platform rotations (about platform-frame axes through its origin)."""
    T, _ = task_pose(model, x)
    cols = [np.concatenate([T[:3, :3] @ a, np.cross(T[:3, 3], T[:3, :3] @ a)]) for a in free_axes]
    return np.column_stack(cols) if cols else np.zeros((6, 0))


def rank(A, tol=1e-9):
    if A.size == 0:
        return 0
    s = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(s > tol * max(1.0, s[0])))


def null_space(A, tol=1e-9):
    if A.shape[0] == 0:
        return np.eye(A.shape[1])
    _, s, vt = np.linalg.svd(A)
    r = int(np.sum(s > tol * max(1.0, s[0]))) if s.size else 0
    return vt[r:].T


def in_span(B, v):
    """Least-squares residual of v in the column space of B."""
    z, *_ = np.linalg.lstsq(B, v, rcond=None)
    return float(np.linalg.norm(B @ z - v))


def actuated_index(model):
    """(limb, joint) of every actuated joint, in limb order then joint order."""
    return [(l, k) for l, limb in enumerate(model["limbs"]) for k, j in enumerate(limb["joints"]) if j.get("actuated")]


def actuator_jacobian(model, qs, x, free_axes):
    """J_theta (n_act x m): actuated joint rates per unit task rates, and the per-limb residuals
    of reaching the task twists (with the free platform rotations) with that limb's joints."""
    Tt = task_twists(model, x)
    N = free_twists(model, x, free_axes)
    rows, residual, limb_rates = [], 0.0, []
    for l, limb in enumerate(model["limbs"]):
        _, J = limb_fk(model, limb, qs[l])
        A = np.hstack([J, -N])
        z, *_ = np.linalg.lstsq(A, Tt, rcond=None)
        residual = max(residual, float(np.abs(A @ z - Tt).max()))
        limb_rates.append(z[: J.shape[1]])
    for l, k in actuated_index(model):
        rows.append(limb_rates[l][k])
    return np.array(rows), residual


def cond(A):
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1])


def limb_ik(model, limb, T_target, q0, free_axes, iters=50):
    """Gauss-Newton on the product of exponentials; returns q and the final pose residual."""
    q = np.array(q0, float)
    R_t, p_t = T_target[:3, :3], T_target[:3, 3]
    keep = [i for i in range(3) if not any(abs(a[i]) > 0.5 for a in free_axes)]  # free axes: platform axes

    def err_jac(q):
        T, J = limb_fk(model, limb, q)
        p = T[:3, 3]
        e_w = rotvec(R_t.T @ T[:3, :3])[keep]
        e_p = p - p_t
        Jw = (R_t.T @ J[:3])[keep]
        Jp = J[3:] + np.cross(J[:3].T, p).T  # point velocity v + w x p
        return np.concatenate([e_w, e_p]), np.vstack([Jw, Jp])

    for _ in range(iters):
        e, Jac = err_jac(q)
        if np.linalg.norm(e) < 1e-14:
            break
        dq, *_ = np.linalg.lstsq(Jac, -e, rcond=None)
        q = q + dq
    e, _ = err_jac(q)
    return q, float(np.linalg.norm(e))


# --- trajectories (numpy evaluation of the sinusoid and point-to-point kinds) ----------------------


def _blend(tau):
    return 126 * tau**5 - 420 * tau**6 + 540 * tau**7 - 315 * tau**8 + 70 * tau**9


def trajectory_samples(traj, n=400):
    kind = traj["kind"]
    if kind == "sinusoid":
        amp = np.asarray(traj["amplitude"], float)
        off = np.asarray(traj.get("offset", np.zeros_like(amp)), float)
        om = np.asarray(traj["omega"], float)
        ph = np.asarray(traj.get("phase", np.zeros_like(amp)), float)
        ts = np.linspace(0.0, traj["duration"], n)
        return ts, off + amp * np.sin(np.outer(ts, om) + ph)
    if kind == "point-to-point":
        wp = np.asarray(traj["waypoints"], float)
        dur = np.asarray(traj["durations"], float)
        starts = np.concatenate([[0.0], np.cumsum(dur)])
        ts = np.linspace(0.0, traj.get("duration", starts[-1]), n)
        xs = []
        for t in ts:
            k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(dur) - 1)
            tau = min(max((t - starts[k]) / dur[k], 0.0), 1.0)
            xs.append(wp[k] + _blend(tau) * (wp[k + 1] - wp[k]))
        return ts, np.array(xs)
    raise AssertionError(kind)


# --- fixtures -----------------------------------------------------------------------------------------


def built(name):
    return getattr(mech, name)()


def shipped_model(name):
    with open(os.path.join(ROOT, "examples", "models", CASES[name][0])) as f:
        return yaml.safe_load(f)


def shipped_trajectory(name):
    with open(os.path.join(ROOT, "examples", "trajectories", CASES[name][1])) as f:
        return yaml.safe_load(f)


NAMES = sorted(CASES)


# --- (a) geometry -------------------------------------------------------------------------------------


def _check_inertia(I):
    I = np.asarray(I, float)
    assert np.allclose(I, I.T, atol=1e-15)
    ev = np.linalg.eigvalsh(I)
    assert ev.min() >= -1e-15
    assert ev[0] + ev[1] >= ev[2] - 1e-12


@pytest.mark.parametrize("name", NAMES)
def test_a_joints_bodies_and_attach_points_are_consistent(name):
    m = built(name)
    T0 = home_pose(m)
    assert m["seapkm"] == 1 and set(task_of(m)) <= set(COORDS)
    assert [c for c in COORDS if c in task_of(m)] == list(task_of(m)), "task coordinates in x y z a b c order"
    _check_inertia(m["platform"]["inertia"])
    for limb in m["limbs"]:
        joints, bodies = limb["joints"], limb["bodies"]
        assert 1 <= len(joints) <= 6 and len(bodies) == len(joints)
        for j in joints:
            assert j["type"] == "revolute"
            assert abs(np.linalg.norm(j["axis"]) - 1.0) < 1e-12, "axes unit"
            if "limits" in j:
                assert j["limits"][0] <= 0.0 <= j["limits"][1]
        for b in bodies:
            assert b["mass"] >= 0
            if b["mass"] > 0:
                _check_inertia(b["inertia"])
        # the platform is the body after the last joint: that joint's own body is massless
        assert bodies[-1]["mass"] == 0
        # attach point: on the last joint's axis at home
        last = joints[-1]
        s = T0[:3, :3] @ np.asarray(limb["attach"]) + T0[:3, 3]
        assert np.linalg.norm(np.cross(s - np.asarray(last["point"]), last["axis"])) < 1e-12
        # rods: the COM of every massive body half-way between its joint and the next
        pts = [np.asarray(j["point"]) for j in joints]
        for k, b in enumerate(bodies):
            if b["mass"] > 0:
                nxt = next(pts[i] for i in range(k + 1, len(pts)) if np.linalg.norm(pts[i] - pts[k]) > 1e-9)
                assert np.allclose(b["com"], 0.5 * (pts[k] + nxt), atol=1e-12)
    n_act = len(actuated_index(m))
    for key in ("stiffness", "motor_inertia", "motor_damping"):
        assert len(m["actuators"][key]) == n_act


@pytest.mark.parametrize("name", ["planar_3rrr", "five_bar", "planar_4rrr_redundant"])
def test_a_planar_mechanisms_lie_in_the_vertical_xy_plane(name):
    m = built(name)
    assert m["gravity"] == [0.0, -9.81, 0.0]
    assert m["platform"]["position"][2] == 0.0
    for limb in m["limbs"]:
        assert len(limb["joints"]) == 3
        assert limb["joints"][0].get("actuated") and not any(j.get("actuated") for j in limb["joints"][1:])
        for j in limb["joints"]:
            assert j["axis"] == [0.0, 0.0, 1.0] and j["point"][2] == 0.0
        b, e, p = (np.asarray(j["point"]) for j in limb["joints"])
        # elbows bent (neither straight nor folded): the link angle well inside (0, pi)
        u, w = e - b, p - e
        angle = math.acos(np.dot(u, w) / np.linalg.norm(u) / np.linalg.norm(w))
        assert 0.5 < angle < math.pi - 0.5
    if name == "five_bar":
        assert m["platform"]["mass"] == 0.0 and not np.any(m["platform"]["inertia"])
        pin = [np.asarray(limb["joints"][2]["point"]) for limb in m["limbs"]]
        assert np.allclose(pin[0], m["platform"]["position"]) and np.allclose(pin[1], pin[0])
    else:
        assert m["platform"]["mass"] > 0 and m["platform"]["inertia"][2][2] > 0
        assert m["platform"]["inertia"][0][0] > 0 and m["platform"]["inertia"][1][1] > 0


def test_a_delta_limbs_are_r_u_u_with_the_forearm_u_axes_as_designed():
    m = built("delta_3ruu")
    p0 = np.asarray(m["platform"]["position"])
    assert p0[2] < 0 and np.allclose(p0[:2], 0), "platform below the base"
    for limb in m["limbs"]:
        j = limb["joints"]
        assert len(j) == 5 and j[0].get("actuated") and not any(x.get("actuated") for x in j[1:])
        ax = [np.asarray(x["axis"]) for x in j]
        pt = [np.asarray(x["point"]) for x in j]
        b, e, p = pt[0], pt[1], pt[3]
        assert abs(b[2]) < 1e-15 and abs(np.dot(ax[0], b)) < 1e-12 and abs(ax[0][2]) < 1e-15, \
            "actuated axis in the base plane, tangent to the base circle"
        assert np.allclose(pt[2], e) and np.allclose(pt[4], p), "U axes intersect"
        assert abs(np.dot(ax[1], ax[2])) < 1e-12 and abs(np.dot(ax[3], ax[4])) < 1e-12, "U axes perpendicular"
        assert np.allclose(ax[1], ax[0]) and np.allclose(ax[4], ax[0]), "U axes along t parallel to the actuated axis"
        assert np.allclose(ax[2], ax[3]), "the two U's middle axes parallel"
        w = (p - e) / np.linalg.norm(p - e)
        assert abs(np.dot(ax[2], w)) < 1e-12, "swing axis normal to the forearm"
        assert abs(np.linalg.norm(e - b) - 0.25) < 1e-12 and abs(np.linalg.norm(p - e) - 0.55) < 1e-12
        assert np.allclose(np.asarray(limb["attach"]) + p0, p)
        masses = [x["mass"] for x in limb["bodies"]]
        assert masses[0] > 0 and masses[2] > 0 and masses[1] == masses[3] == masses[4] == 0
    assert m["platform"]["mass"] > 0


# --- (b) - (e) screw spaces at home -------------------------------------------------------------------


def _home_data(name):
    m = built(name)
    x0 = np.zeros(len(task_of(m)))
    Js = [limb_fk(m, limb, np.zeros(len(limb["joints"])))[1] for limb in m["limbs"]]
    return m, x0, Js, task_twists(m, x0), free_twists(m, x0, CASES[name][2])


@pytest.mark.parametrize("name", NAMES)
def test_b_limb_screw_matrices_have_full_column_rank(name):
    _, _, Js, _, _ = _home_data(name)
    for J in Js:
        assert rank(J) == J.shape[1]


@pytest.mark.parametrize("name", NAMES)
def test_c_task_twists_lie_in_every_limb_column_space(name):
    _, _, Js, Tt, N = _home_data(name)
    for J in Js:
        for v in np.hstack([Tt, N]).T:
            assert in_span(J, v) < TOL


@pytest.mark.parametrize("name", NAMES)
def test_d_limb_column_spaces_intersect_in_the_task_twists(name):
    _, _, Js, Tt, N = _home_data(name)
    # intersection of column spaces = null space of the stacked complements
    complements = np.hstack([null_space(J.T) for J in Js])
    inter = null_space(complements.T)
    expected = np.hstack([Tt, N])
    assert inter.shape[1] == expected.shape[1] == rank(expected)
    assert rank(np.hstack([inter, expected])) == expected.shape[1]


@pytest.mark.parametrize("name", NAMES)
def test_e_actuators_lock_the_task_motion(name):
    m, x0, Js, Tt, N = _home_data(name)
    act = actuated_index(m)
    n_task = len(task_of(m))
    assert len(act) == (4 if name == "planar_4rrr_redundant" else n_task)
    if len(act) > n_task:
        assert m["actuators"]["redundancy"] == "minimum-norm"
    else:
        assert "redundancy" not in m["actuators"]
    # unknowns: platform twist V (6), per limb its joint rates and free-rotation rates;
    # equations: J_l dq_l - N dpsi_l = V for every limb, actuated dq = 0
    sizes = [J.shape[1] + N.shape[1] for J in Js]
    n = 6 + sum(sizes)
    rows = []
    off = 6
    for J, size in zip(Js, sizes):
        blk = np.zeros((6, n))
        blk[:, :6] = -np.eye(6)
        blk[:, off:off + J.shape[1]] = J
        blk[:, off + J.shape[1]:off + size] = -N
        rows.append(blk)
        off += size
    offsets = np.cumsum([6] + sizes[:-1])
    for l, k in act:
        r = np.zeros((1, n))
        r[0, offsets[l] + k] = 1.0
        rows.append(r)
    Z = null_space(np.vstack(rows))
    V = Z[:6]
    # what is left of the platform motion is only the free pin rotation (none but the five-bar)
    if N.shape[1]:
        V = V - N @ np.linalg.lstsq(N, V, rcond=None)[0]
    assert np.abs(V).max(initial=0.0) < TOL
    # and the actuator Jacobian has full rank
    qs = [np.zeros(len(limb["joints"])) for limb in m["limbs"]]
    Jt, res = actuator_jacobian(m, qs, x0, CASES[name][2])
    assert res < TOL and Jt.shape == (len(act), n_task) and rank(Jt) == n_task


# --- shipped files ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_shipped_models_are_what_the_generator_builds(name):
    try:
        assert_same_structure(shipped_model(name), make.MODELS[name][0]())
    except AssertionError as e:
        raise AssertionError(f"{CASES[name][0]} is stale: rerun make_mechanisms.py ({e})") from None
    assert make.MODELS[name][0]() == built(name)


@pytest.mark.parametrize("name", NAMES)
def test_shipped_trajectories_match_their_model(name):
    m, traj = shipped_model(name), shipped_trajectory(name)
    assert traj["seapkm"] == 1
    assert traj.get("coordinates", task_of(m)) == task_of(m)
    n = len(task_of(m))
    for key in ("offset", "amplitude", "omega", "phase"):
        if key in traj:
            assert len(traj[key]) == n
    for wp in traj.get("waypoints", []):
        assert len(wp) == n


# --- reachability along the shipped trajectories ------------------------------------------------------


def trajectory_report(name, n=400):
    """IK along the trajectory: (max residual, max limb cond, max actuator cond, joint values)."""
    m, traj = shipped_model(name), shipped_trajectory(name)
    free = CASES[name][2]
    _, xs = trajectory_samples(traj, n)
    qs = [np.zeros(len(limb["joints"])) for limb in m["limbs"]]
    worst_res, worst_limb, worst_act, history = 0.0, 0.0, 0.0, []
    for x in xs:
        T_target, _ = task_pose(m, x)
        new = []
        for limb, q0 in zip(m["limbs"], qs):
            q, res = limb_ik(m, limb, T_target, q0, free)
            worst_res = max(worst_res, res)
            _, J = limb_fk(m, limb, q)
            worst_limb = max(worst_limb, cond(J))
            # the full pose, also in the directions the IK left free, is the platform's
            T, _ = limb_fk(m, limb, q)
            assert np.linalg.norm(T[:3, 3] - T_target[:3, 3]) < 1e-10
            new.append(q)
        qs = new
        Jt, res = actuator_jacobian(m, qs, x, free)
        assert res < 1e-8, "task twists in every limb's column space along the trajectory"
        worst_act = max(worst_act, cond(Jt))
        history.append([q.copy() for q in qs])
    return worst_res, worst_limb, worst_act, history


@pytest.mark.parametrize("name", NAMES)
def test_shipped_trajectories_are_reachable_and_well_conditioned(name):
    m = shipped_model(name)
    res, c_limb, c_act, history = trajectory_report(name)
    assert res < 1e-11
    assert c_limb < 1e4 and c_act < 1e4
    for l, limb in enumerate(m["limbs"]):
        q = np.array([h[l] for h in history])
        # continuous branch: no jumps between samples
        assert np.abs(np.diff(q, axis=0)).max() < 0.1
        for k, j in enumerate(limb["joints"]):
            if "limits" in j:
                lo, hi = j["limits"]
                assert lo <= q[:, k].min() and q[:, k].max() <= hi, f"{limb['name']}.joints[{k}] leaves its limits"
