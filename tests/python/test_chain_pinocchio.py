"""Serial-chain kinematics and inverse dynamics against Pinocchio (an independent library).

The Pinocchio model is built from the same joint/body dicts by `chain_references.to_pinocchio`;
its joint frames coincide with seapkm's body frames (world orientation at home, origin at the joint
point for revolute joints, the previous origin for prismatic ones: checked below). Pinocchio orders
twists [v; w] and forces [f; m]; seapkm [w; v] and [m; f].

Tolerances: both libraries evaluate the same O(n) recursions in double precision, so differences are
roundoff: measured below 3e-15 relative to the magnitude of the compared quantity for up to 10
joints. We allow 1e-11 relative (x3000 margin for other seeds/compilers); any modelling error
(wrong frame, missing parallel-axis term, sign) shows up at 1e-3 or larger.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import seapkm
from chain_references import (
    G_EARTH,
    chain_to_pinocchio,
    random_chain,
    random_chain_spec,
    random_pose,
    random_state,
    swap6,
)

REL = 1e-11  # relative roundoff tolerance (see module docstring)
N_CHAINS = 100


def pin_eval(fn, model, *args):
    """Call a Pinocchio algorithm with fresh data and return copies of its outputs.

    Pinocchio's Python results can be views into `data`: keep `data` alive while copying."""
    data = model.createData()
    out = fn(model, data, *args)
    if isinstance(out, tuple):
        return tuple(np.array(o, copy=True) for o in out)
    return np.array(out, copy=True)


def rel_err(a, ref) -> float:
    """Max abs difference relative to (1 + max |ref|)."""
    a, ref = np.asarray(a), np.asarray(ref)
    return float(np.max(np.abs(a - ref)) / (1.0 + np.max(np.abs(ref))))


def make_case(seed: int, with_tip: bool = False):
    """Chain number `seed`: n = 1 + seed % 10 joints; even seeds Earth gravity, odd seeds a random
    gravity vector; ~20 % massless bodies; random state."""
    rng = np.random.default_rng(1000 + seed)
    n = 1 + seed % 10
    gravity = G_EARTH if seed % 2 == 0 else rng.normal(size=3) * 6.0
    tip = random_pose(rng) if with_tip else None
    chain = random_chain(rng, n=n, gravity=gravity, tip=tip)
    model, frame_id = chain_to_pinocchio(chain, tip=tip)
    state = random_state(rng, chain)
    return chain, model, frame_id, state


@pytest.fixture(scope="module")
def cases():
    return [make_case(s) for s in range(N_CHAINS)]


@pytest.fixture(scope="module")
def tip_cases():
    return [make_case(s, with_tip=True) for s in range(20)]


def test_random_chains_cover_both_joint_types_and_massless_bodies(cases):
    kinds = [j["type"] for c in cases for j in c[0].joints]
    massless = [b["mass"] == 0 for c in cases for b in c[0].bodies]
    assert len(cases) >= 50
    assert kinds.count("revolute") > 50 and kinds.count("prismatic") > 30
    assert 0.1 < np.mean(massless) < 0.3
    assert {c[0].n for c in cases} == set(range(1, 11))


def test_Q_equals_pinocchio_rnea_on_random_chains(cases):
    worst = 0.0
    for seed, (chain, model, _, (q, dq, d2q, d3q, d4q)) in enumerate(cases):
        Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
        tau = pin_eval(pin.rnea, model, q, dq, d2q)
        e = rel_err(Q, tau)
        assert e < REL, f"chain {seed} ({chain!r}): Q differs from pin.rnea, rel err {e:.2e}"
        worst = max(worst, e)
    print(f"\nworst rel err Q vs pin.rnea: {worst:.2e}")


def test_Q_with_zero_gravity_equals_pinocchio_rnea(cases):
    # gravity handled as a base acceleration must vanish cleanly when g = 0
    for seed, (chain, _, _, (q, dq, d2q, d3q, d4q)) in enumerate(cases[:20]):
        c0 = seapkm.Chain(chain.joints, chain.bodies, gravity=[0, 0, 0])
        model, _ = chain_to_pinocchio(c0)
        Q, _, _ = seapkm.chain_inverse_dynamics_dt(c0, q, dq, d2q, d3q, d4q)
        tau = pin_eval(pin.rnea, model, q, dq, d2q)
        assert rel_err(Q, tau) < REL, f"chain {seed}"


def test_dQ_equals_pinocchio_rnea_derivatives_by_chain_rule(cases):
    # d/dt tau(q, dq, d2q) = dtau/dq dq + dtau/dv d2q + M d3q
    worst = 0.0
    for seed, (chain, model, _, (q, dq, d2q, d3q, d4q)) in enumerate(cases):
        _, dQ, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
        parts = pin_eval(pin.computeRNEADerivatives, model, q, dq, d2q)
        # eigenpy may hand back 1x1 matrices squeezed: force (n, n)
        dtau_dq, dtau_dv, M = (np.asarray(p).reshape(chain.n, chain.n) for p in parts)
        M = np.triu(M) + np.triu(M, 1).T  # Pinocchio fills the upper triangle only
        ref = dtau_dq @ dq + dtau_dv @ d2q + M @ d3q
        e = rel_err(dQ, ref)
        assert e < REL, f"chain {seed} ({chain!r}): dQ differs from Pinocchio chain rule, rel err {e:.2e}"
        worst = max(worst, e)
    print(f"\nworst rel err dQ vs Pinocchio RNEA derivatives: {worst:.2e}")


def test_forward_kinematics_equals_pinocchio_oMi(cases):
    for seed, (chain, model, _, (q, *_)) in enumerate(cases):
        data = model.createData()
        pin.forwardKinematics(model, data, q)
        C = seapkm.chain_forward_kinematics(chain, q)
        assert C.shape == (chain.n, 4, 4)
        for k in range(chain.n):
            # poses are O(1): roundoff only
            np.testing.assert_allclose(C[k], data.oMi[k + 1].homogeneous, rtol=0, atol=1e-12,
                                       err_msg=f"chain {seed} body {k}")


def test_forward_kinematics_at_home_has_world_orientation_and_joint_point_origins(cases):
    # the frame convention the Pinocchio conversion relies on, derived from the dicts alone
    for seed, (chain, *_) in enumerate(cases):
        C0 = seapkm.chain_forward_kinematics(chain, np.zeros(chain.n))
        origin = np.zeros(3)
        for k, j in enumerate(chain.joints):
            if j["type"] == "revolute":
                origin = np.asarray(j["point"], dtype=float)
            expected = np.eye(4)
            expected[:3, 3] = origin
            np.testing.assert_allclose(C0[k], expected, rtol=0, atol=1e-14, err_msg=f"chain {seed} body {k}")


def test_body_frames_home_equal_pinocchio_home_joint_frames(cases):
    for seed, (chain, model, _, _) in enumerate(cases[:20]):
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        A = np.asarray(chain.body_frames_home)
        assert A.shape == (chain.n, 4, 4)
        for k in range(chain.n):
            np.testing.assert_allclose(A[k], data.oMi[k + 1].homogeneous, rtol=0, atol=1e-14,
                                       err_msg=f"chain {seed} body {k}")


def test_spatial_inertias_equal_pinocchio_inertias_in_body_frames(cases):
    # same frames, so M_seapkm = P M_pin P with P swapping the [v; w] halves
    P = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
    for seed, (chain, model, _, _) in enumerate(cases[:20]):
        M = np.asarray(chain.spatial_inertias)
        assert M.shape == (chain.n, 6, 6)
        for k in range(chain.n):
            ref = P @ model.inertias[k + 1].matrix() @ P
            np.testing.assert_allclose(M[k], ref, rtol=0, atol=1e-12, err_msg=f"chain {seed} body {k}")


def test_body_twists_equal_pinocchio_local_velocities_and_accelerations(cases):
    worst = 0.0
    for seed, (chain, model, _, (q, dq, d2q, d3q, d4q)) in enumerate(cases):
        data = model.createData()
        pin.forwardKinematics(model, data, q, dq, d2q)
        V, dV, _, _ = seapkm.chain_twist_derivatives(chain, q, dq, d2q, d3q, d4q)
        assert V.shape == dV.shape == (chain.n, 6)
        for k in range(chain.n):
            v_ref = swap6(data.v[k + 1].vector)
            # Pinocchio's data.a is the derivative of the body-fixed twist (spatial acceleration in
            # the local frame), i.e. dV without gravity
            a_ref = swap6(data.a[k + 1].vector)
            e = max(rel_err(V[k], v_ref), rel_err(dV[k], a_ref))
            assert e < REL, f"chain {seed} body {k}: rel err {e:.2e}"
            worst = max(worst, e)
    print(f"\nworst rel err V, dV vs Pinocchio v, a: {worst:.2e}")


def test_twist_derivative_with_gravity_equals_pinocchio_a_gf(cases):
    for seed, (chain, model, _, (q, dq, d2q, d3q, d4q)) in enumerate(cases):
        data = model.createData()
        pin.rnea(model, data, q, dq, d2q)  # fills data.a_gf = a - gravity (local)
        _, dV, _, _ = seapkm.chain_twist_derivatives(chain, q, dq, d2q, d3q, d4q, include_gravity=True)
        for k in range(chain.n):
            assert rel_err(dV[k], swap6(data.a_gf[k + 1].vector)) < REL, f"chain {seed} body {k}"


def test_terminal_jacobian_equals_pinocchio_local_joint_jacobian(cases):
    worst = 0.0
    for seed, (chain, model, _, (q, dq, d2q, d3q, _)) in enumerate(cases):
        data = model.createData()
        J, dJ, _, _ = seapkm.chain_jacobian_derivatives(chain, q, dq, d2q, d3q)
        assert J.shape == (6, chain.n)
        Jp = swap6(pin.computeJointJacobian(model, data, q, chain.n).reshape(6, chain.n))
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        dJp = swap6(pin.getJointJacobianTimeVariation(model, data, chain.n, pin.LOCAL).reshape(6, chain.n))
        e = max(rel_err(J, Jp), rel_err(dJ, dJp))
        assert e < REL, f"chain {seed}: J/dJ rel err {e:.2e}"
        worst = max(worst, e)
    print(f"\nworst rel err J, dJ vs Pinocchio LOCAL: {worst:.2e}")


def test_terminal_jacobian_with_tip_equals_pinocchio_local_frame_jacobian(tip_cases):
    for seed, (chain, model, fid, (q, dq, d2q, d3q, _)) in enumerate(tip_cases):
        data = model.createData()
        J, dJ, _, _ = seapkm.chain_jacobian_derivatives(chain, q, dq, d2q, d3q)
        Jp = swap6(pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL).reshape(6, chain.n))
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        dJp = swap6(pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL).reshape(6, chain.n))
        assert rel_err(J, Jp) < REL, f"tip chain {seed}: J"
        assert rel_err(dJ, dJp) < REL, f"tip chain {seed}: dJ"
        # the terminal pose is the tip frame
        pin.updateFramePlacements(model, data)
        C = seapkm.chain_forward_kinematics(chain, q)
        np.testing.assert_allclose(C[-1], data.oMf[fid].homogeneous, rtol=0, atol=1e-12)


def test_Q_with_tip_frame_equals_pinocchio_rnea(tip_cases):
    # moving the last body's frame to the tip must not change the dynamics
    for seed, (chain, model, _, (q, dq, d2q, d3q, d4q)) in enumerate(tip_cases):
        Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
        tau = pin_eval(pin.rnea, model, q, dq, d2q)
        assert rel_err(Q, tau) < REL, f"tip chain {seed}"


def test_Q_is_affine_in_acceleration_with_pinocchio_crba_mass_matrix(cases):
    worst = 0.0
    for seed, (chain, model, _, (q, dq, _, d3q, d4q)) in enumerate(cases):
        n = chain.n
        M = np.asarray(pin_eval(pin.crba, model, q)).reshape(n, n)
        M = np.triu(M) + np.triu(M, 1).T
        # one batch: row 0 has d2q = 0, row k+1 has d2q = e_k; dq arbitrary (bias cancels)
        d2q_b = np.vstack([np.zeros(n), np.eye(n)])
        rep = lambda x: np.tile(x, (n + 1, 1))  # noqa: E731
        Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, rep(q), rep(dq), d2q_b, rep(d3q), rep(d4q))
        M_seapkm = (Q[1:] - Q[0]).T  # column k = Q(e_k) - Q(0)
        # the difference of two O(|Q|) numbers: roundoff relative to |Q| plus |M|
        scale = 1.0 + np.max(np.abs(Q)) + np.max(np.abs(M))
        e = float(np.max(np.abs(M_seapkm - M)) / scale)
        assert e < REL, f"chain {seed}: M rel err {e:.2e}"
        worst = max(worst, e)
    print(f"\nworst rel err M (from Q linearity) vs pin.crba: {worst:.2e}")


def _tip_cases_mixed():
    """Chains without and with a tip frame, with a random tip wrench history."""
    out = []
    for s in range(24):
        chain, model, fid, state = make_case(s, with_tip=(s % 2 == 1))
        rng = np.random.default_rng(5000 + s)
        W = rng.normal(size=(3, 6)) * np.array([1.0, 1.0, 1.0, 5.0, 5.0, 5.0])
        out.append((chain, model, fid, state, W))
    return out


def test_tip_wrench_adds_JT_W_and_its_derivatives():
    # Q_W = Q_0 + J^T W,  dQ_W = dQ_0 + dJ^T W + J^T dW,  d2Q_W = d2Q_0 + d2J^T W + 2 dJ^T dW + J^T d2W
    for seed, (chain, _, _, (q, dq, d2q, d3q, d4q), W) in enumerate(_tip_cases_mixed()):
        Q0, dQ0, d2Q0 = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
        QW, dQW, d2QW = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q, tip_wrench=W)
        J, dJ, d2J, _ = seapkm.chain_jacobian_derivatives(chain, q, dq, d2q, d3q)
        assert rel_err(QW, Q0 + J.T @ W[0]) < REL, f"chain {seed}: Q"
        assert rel_err(dQW, dQ0 + dJ.T @ W[0] + J.T @ W[1]) < REL, f"chain {seed}: dQ"
        ref2 = d2Q0 + d2J.T @ W[0] + 2 * dJ.T @ W[1] + J.T @ W[2]
        assert rel_err(d2QW, ref2) < REL, f"chain {seed}: d2Q"


def test_tip_wrench_equals_pinocchio_rnea_with_opposite_external_force():
    for seed, (chain, model, fid, (q, dq, d2q, d3q, d4q), W) in enumerate(_tip_cases_mixed()):
        QW, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q, tip_wrench=W)
        # the wrench the tip exerts on the environment = minus the external force on the body
        f_tip = pin.Force(-W[0, 3:], -W[0, :3])  # Force(linear, angular), in the tip frame
        if fid is not None:
            f_joint = model.frames[fid].placement.act(f_tip)  # to the last joint's local frame
        else:
            f_joint = f_tip  # no tip: the terminal frame is the last joint frame
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        fext[chain.n] = f_joint
        tau = pin_eval(pin.rnea, model, q, dq, d2q, fext)
        assert rel_err(QW, tau) < REL, f"chain {seed} (tip={fid is not None})"


def test_pinocchio_conversion_is_not_trivially_equal_for_a_wrong_model():
    # guard: the comparison can fail. Drop the parallel-axis shift in the Pinocchio model (COM at
    # the joint origin) and the rnea results must disagree.
    rng = np.random.default_rng(7)
    joints, bodies = random_chain_spec(rng, types="RRR", massless_fraction=0.0)
    chain = seapkm.Chain(joints, bodies)
    wrong = [dict(b, com=(np.asarray(j.get("point", np.zeros(3)), float)).tolist()) for j, b in zip(joints, bodies)]
    from chain_references import to_pinocchio

    model, _ = to_pinocchio(joints, wrong, chain.gravity)
    q, dq, d2q, d3q, d4q = random_state(rng, chain)
    Q, _, _ = seapkm.chain_inverse_dynamics_dt(chain, q, dq, d2q, d3q, d4q)
    tau = pin_eval(pin.rnea, model, q, dq, d2q)
    assert rel_err(Q, tau) > 1e-3
