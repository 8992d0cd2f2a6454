"""Physics checks of the serial-chain inverse dynamics, independent of its backward pass.

- Power balance: Q . dq = dE/dt (+ the power W . V_tip delivered through a tip wrench), with
  E = kinetic + potential energy computed here from forward-kinematics poses and the world-frame
  COMs and inertias of the body dicts; body velocities come from differences of those poses, not
  from the library's twists.
- Statics: at rest Q is the gravity load (moments/forces of the outboard weights about/along the
  current joint axes), and dQ = d2Q = 0.
- Massless chains give Q = 0 exactly; closed forms for a prismatic-only chain and a pendulum.
"""

from __future__ import annotations

import numpy as np
import pytest

import seapkm
from chain_references import (
    G_EARTH,
    STENCIL4,
    Trajectory,
    random_chain,
    random_chain_spec,
    random_pose,
    random_state,
    stencil_apply,
    stencil_times,
    vee,
)


def body_motion(chain, C, C0):
    """World COM positions (..., n, 3) and world inertias about the COMs (..., n, 3, 3) of all
    bodies for FK poses C, from the home poses C0 and the home-world data in the body dicts."""
    G = C @ np.linalg.inv(C0)  # rigid displacement of each body from home
    R, r = G[..., :3, :3], G[..., :3, 3]
    com = np.array([b.get("com", [0.0, 0.0, 0.0]) for b in chain.bodies], dtype=float)
    I = np.array([b.get("inertia", np.zeros((3, 3))) for b in chain.bodies], dtype=float)
    p = np.einsum("...kij,kj->...ki", R, com) + r
    Iw = R @ I @ np.swapaxes(R, -1, -2)
    return p, Iw, R


def energy_along(chain, traj, t, hv):
    """E(t) for times t (N,), velocities by a 5-point stencil of step hv on FK poses."""
    masses = np.array([b["mass"] for b in chain.bodies], dtype=float)
    C0 = seapkm.chain_forward_kinematics(chain, np.zeros(chain.n))
    tt = stencil_times(t, hv, STENCIL4)
    C = seapkm.chain_forward_kinematics(chain, traj.derivative(tt, 0))  # one batch call
    p, _, R = body_motion(chain, C, C0)
    pd = stencil_apply(p, len(t), hv, STENCIL4)
    Rd = stencil_apply(R, len(t), hv, STENCIL4)
    Cc = seapkm.chain_forward_kinematics(chain, traj.derivative(t, 0))
    pc, Iw, Rc = body_motion(chain, Cc, C0)
    W = Rd @ np.swapaxes(Rc, -1, -2)  # omega~ (world)
    omega = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
    kinetic = 0.5 * np.einsum("k,nki,nki->n", masses, pd, pd) + 0.5 * np.einsum("nki,nkij,nkj->n", omega, Iw, omega)
    potential = -np.einsum("k,nki,i->n", masses, pc, chain.gravity)
    return kinetic + potential


# step sizes for the nested 5-point stencils: velocities (hv) and dE/dt (hE). Velocity errors are
# hv^4/30 |p^(5)| ~ 1e-13 plus roundoff eps/hv ~ 1e-13 (relative); differentiating E amplifies its
# roundoff by 1/hE ~ 1e3, giving ~1e-10 relative to the power scale; measured worst 1.1e-10.
HV, HE = 1e-3, 1e-3
POWER_TOL = 3e-9  # relative to 1 + sum |Q_i dq_i| (30x margin); a missing dynamic term gives >= 1e-3


CASES = [(s, 1 + s % 10, s % 3 == 1) for s in range(20)]


@pytest.mark.parametrize("seed,n,with_tip", CASES)
def test_power_balance_Q_dot_dq_equals_energy_rate(seed, n, with_tip):
    rng = np.random.default_rng(3000 + seed)
    gravity = G_EARTH if seed % 2 == 0 else rng.normal(size=3) * 6.0
    tip = random_pose(rng) if with_tip else None
    chain = random_chain(rng, n=n, gravity=gravity, tip=tip)
    traj = Trajectory(rng, chain.n)
    t = rng.uniform(-2, 2, 3)
    E = energy_along(chain, traj, stencil_times(t, HE, STENCIL4), HV)
    dE = stencil_apply(E, len(t), HE, STENCIL4)
    q, dq, d2q, d3q, d4q = traj.state(t)
    Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
    power = np.sum(Q * dq, axis=1)
    scale = 1.0 + np.max(np.sum(np.abs(Q * dq), axis=1))
    e = float(np.max(np.abs(power - dE)) / scale)
    print(f"\nchain {seed} (n={chain.n}): power balance rel err {e:.2e}")
    assert e < POWER_TOL, f"{chain!r}: Q.dq = {power}, dE/dt = {dE}"


def test_power_balance_rejects_torques_without_inertial_terms():
    # guard: the gravity-only load (Q at zero acceleration and velocity) violates the balance
    rng = np.random.default_rng(3100)
    chain = random_chain(rng, n=4, massless_fraction=0.0)
    traj = Trajectory(rng, chain.n)
    t = rng.uniform(-2, 2, 3)
    dE = stencil_apply(energy_along(chain, traj, stencil_times(t, HE, STENCIL4), HV), len(t), HE, STENCIL4)
    q, dq, d2q, d3q, d4q = traj.state(t)
    z = np.zeros_like(q)
    Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, z, z, z, z)
    power = np.sum(Q * dq, axis=1)
    assert np.max(np.abs(power - dE)) / (1 + np.max(np.sum(np.abs(Q * dq), axis=1))) > 1e-3


@pytest.mark.parametrize("seed", range(6))
def test_power_balance_with_tip_wrench_includes_power_delivered_to_environment(seed):
    # Q . dq = dE/dt + W . V_tip: W is what the tip exerts on the environment, in the terminal frame;
    # V_tip from differences of the terminal pose (V^ = C^-1 dC/dt)
    rng = np.random.default_rng(3500 + seed)
    chain = random_chain(rng, n=2 + seed, tip=random_pose(rng) if seed % 2 else None)
    traj = Trajectory(rng, chain.n)
    t = rng.uniform(-2, 2, 3)
    W = rng.normal(size=(3, 6)) * 5
    E = energy_along(chain, traj, stencil_times(t, HE, STENCIL4), HV)
    dE = stencil_apply(E, len(t), HE, STENCIL4)
    C = seapkm.chain_forward_kinematics(chain, traj.derivative(stencil_times(t, HV, STENCIL4), 0))[:, -1]
    dC = stencil_apply(C, len(t), HV, STENCIL4)
    Vhat = np.linalg.inv(seapkm.chain_forward_kinematics(chain, traj.derivative(t, 0))[:, -1]) @ dC
    V_tip = np.concatenate([np.stack([vee(X[:3, :3]) for X in Vhat]), Vhat[:, :3, 3]], axis=1)
    q, dq, d2q, d3q, d4q = traj.state(t)
    Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q, tip_wrench=W)
    power = np.sum(Q * dq, axis=1)
    ref = dE + V_tip @ W[0]
    scale = 1.0 + np.max(np.sum(np.abs(Q * dq), axis=1))
    e = float(np.max(np.abs(power - ref)) / scale)
    assert e < POWER_TOL, f"{chain!r}: rel err {e:.2e}"


def gravity_load(chain, q):
    """Joint forces that hold the chain at rest at q, from FK poses and the dicts only: for joint j,
    minus the moment (revolute) or force (prismatic) of the outboard weights about/along its
    current axis."""
    C0 = seapkm.chain_forward_kinematics(chain, np.zeros(chain.n))
    C = seapkm.chain_forward_kinematics(chain, q)
    p, _, R = body_motion(chain, C, C0)
    G = C @ np.linalg.inv(C0)
    weights = np.array([b["mass"] for b in chain.bodies])[:, None] * chain.gravity  # (n, 3)
    out = np.zeros(chain.n)
    for j, joint in enumerate(chain.joints):
        axis = np.asarray(joint["axis"], float)
        e = G[j, :3, :3] @ (axis / np.linalg.norm(axis))  # the axis moves with body j
        if joint["type"] == "revolute":
            a = G[j, :3, :3] @ np.asarray(joint["point"], float) + G[j, :3, 3]
            out[j] = -e @ np.sum(np.cross(p[j:] - a, weights[j:]), axis=0)
        else:
            out[j] = -e @ np.sum(weights[j:], axis=0)
    return out


@pytest.mark.parametrize("seed", range(20))
def test_static_Q_is_gravity_load_and_its_derivatives_vanish(seed):
    rng = np.random.default_rng(4000 + seed)
    gravity = G_EARTH if seed % 2 == 0 else rng.normal(size=3) * 6.0
    chain = random_chain(rng, n=1 + seed % 10, gravity=gravity, tip=random_pose(rng) if seed % 4 == 3 else None)
    q = random_state(rng, chain)[0]
    z = np.zeros(chain.n)
    Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(chain, q, z, z, z, z)
    ref = gravity_load(chain, q)
    # same quantity by two roundoff-level computations of size O(10 |g|): 1e-12 relative
    np.testing.assert_allclose(Q, ref, rtol=0, atol=1e-12 * (1 + np.max(np.abs(ref))))
    # at rest nothing changes to second order: dQ = dQ/dq dq + ... = 0 exactly in exact arithmetic
    np.testing.assert_allclose(dQ, 0, atol=1e-12 * (1 + np.max(np.abs(ref))))
    np.testing.assert_allclose(d2Q, 0, atol=1e-12 * (1 + np.max(np.abs(ref))))


def test_static_gravity_load_is_not_zero_for_a_generic_chain():
    # guard for the statics test: the reference is a nontrivial number
    rng = np.random.default_rng(4100)
    chain = random_chain(rng, n=4, massless_fraction=0.0)
    assert np.min(np.abs(gravity_load(chain, random_state(rng, chain)[0]))) > 1e-3


@pytest.mark.parametrize("explicit_zero_inertia", [False, True])
def test_massless_chain_gives_zero_Q_dQ_d2Q(explicit_zero_inertia):
    rng = np.random.default_rng(4200)
    joints, _ = random_chain_spec(rng, types="RPRRPR")
    if explicit_zero_inertia:
        bodies = [{"mass": 0, "com": rng.normal(size=3).tolist(), "inertia": np.zeros((3, 3)).tolist()} for _ in joints]
    else:
        bodies = [{"mass": 0} for _ in joints]
    chain = seapkm.Chain(joints, bodies, gravity=[1.0, -2.0, -9.81])
    state = random_state(rng, chain, N=5, scale=3.0)
    for out in seapkm.chain_inverse_dynamics_dt(chain, *state):
        # no body contributes: the backward pass carries a zero wrench, exactly
        np.testing.assert_array_equal(out, 0.0)


def test_joints_with_only_massless_outboard_bodies_carry_zero_load():
    rng = np.random.default_rng(4300)
    joints, bodies = random_chain_spec(rng, types="RRPRR", massless_fraction=0.0)
    bodies[3] = {"mass": 0}
    bodies[4] = {"mass": 0}
    chain = seapkm.Chain(joints, bodies)
    Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(chain, *random_state(rng, chain, N=4))
    for out in (Q, dQ, d2Q):
        np.testing.assert_array_equal(out[:, 3:], 0.0)
        assert np.all(np.abs(out[:, :3]) > 0)


@pytest.mark.parametrize("seed", range(5))
def test_prismatic_only_chain_matches_closed_form(seed):
    # bodies only translate: p_k = c_k + sum_{i<=k} e_i q_i, so
    #   Q_j   = e_j . sum_{k>=j} m_k (sum_{i<=k} e_i d2q_i - g)
    #   dQ_j  = e_j . sum_{k>=j} m_k  sum_{i<=k} e_i d3q_i
    #   d2Q_j = e_j . sum_{k>=j} m_k  sum_{i<=k} e_i d4q_i
    # independent of q and dq (no rotation, no velocity products)
    rng = np.random.default_rng(4400 + seed)
    n = 1 + 2 * seed
    joints, bodies = random_chain_spec(rng, types="P" * n, massless_fraction=0.2)
    g = rng.normal(size=3) * 5
    chain = seapkm.Chain(joints, bodies, gravity=g)
    E = np.array([np.asarray(j["axis"]) / np.linalg.norm(j["axis"]) for j in joints])  # (n, 3)
    m = np.array([b["mass"] for b in bodies])
    q, dq, d2q, d3q, d4q = random_state(rng, chain, N=6, scale=2.0)

    def closed_form(acc, gravity):
        a = np.cumsum(acc[:, :, None] * E[None], axis=1) - gravity  # (N, n, 3) per-body acceleration
        F = np.cumsum((m[None, :, None] * a)[:, ::-1], axis=1)[:, ::-1]  # outboard sums
        return np.einsum("nkj,kj->nk", F, E)

    Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
    scale = 1 + np.max(np.abs(Q))
    # roundoff only: 1e-13 relative to the O(10..100) magnitudes
    np.testing.assert_allclose(Q, closed_form(d2q, g), rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(dQ, closed_form(d3q, 0 * g), rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(d2Q, closed_form(d4q, 0 * g), rtol=0, atol=1e-13 * scale)


@pytest.mark.parametrize("seed", range(5))
def test_single_revolute_pendulum_matches_closed_form(seed):
    # fixed-axis rotation about unit e through a: Q = I_a d2q + tau_g(q), with
    # I_a = e^T I_c e + m |e x (c - a)|^2 and tau_g = -e . ((p - a) x m g), p - a = R(q)(c - a);
    # d/dq (p - a) = e x (p - a), so with u(q) = p - a:
    #   dQ  = I_a d3q + tau_g'(q) dq,  d2Q = I_a d4q + tau_g''(q) dq^2 + tau_g'(q) d2q
    rng = np.random.default_rng(4500 + seed)
    joints, bodies = random_chain_spec(rng, types="R", massless_fraction=0.0)
    g = rng.normal(size=3) * 5
    chain = seapkm.Chain(joints, bodies, gravity=g)
    e = np.asarray(joints[0]["axis"]) / np.linalg.norm(joints[0]["axis"])
    a = np.asarray(joints[0]["point"])
    m, c, Ic = bodies[0]["mass"], np.asarray(bodies[0]["com"]), np.asarray(bodies[0]["inertia"])
    Ia = e @ Ic @ e + m * np.sum(np.cross(e, c - a) ** 2)
    q, dq, d2q, d3q, d4q = (x[:, 0] for x in random_state(rng, chain, N=6, scale=2.0))
    K = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    tau = lambda u: -e @ np.cross(u, m * g)  # noqa: E731  (linear in u)
    Q_ref, dQ_ref, d2Q_ref = [], [], []
    for qi, d1, d2, d3, d4 in zip(q, dq, d2q, d3q, d4q):
        R = np.eye(3) + np.sin(qi) * K + (1 - np.cos(qi)) * K @ K
        u = R @ (c - a)
        Q_ref.append(Ia * d2 + tau(u))
        dQ_ref.append(Ia * d3 + tau(K @ u) * d1)
        d2Q_ref.append(Ia * d4 + tau(K @ K @ u) * d1**2 + tau(K @ u) * d2)
    Q, dQ, d2Q = seapkm.chain_inverse_dynamics_dt(chain, q[:, None], dq[:, None], d2q[:, None], d3q[:, None], d4q[:, None])
    scale = 1 + np.max(np.abs(Q_ref))
    np.testing.assert_allclose(Q[:, 0], Q_ref, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(dQ[:, 0], dQ_ref, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(d2Q[:, 0], d2Q_ref, rtol=0, atol=1e-13 * scale)

