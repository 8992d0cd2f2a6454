"""Every example model against MuJoCo, one parametrised set: the hexapod torso, the planar 3-RRR, the
five-bar (massless end pin), the Delta 3-RUU, the redundantly actuated 4-RRR, and test_report's mixed
planar model (a limb with two actuated prismatic joints, a passive limb).

The MJCF comes from seapkm.mjcf.to_mjcf (its docstring explains the construction): connects replace
the S joints of the torso's UPS legs and the platform pins of the RRR limbs (the 4-RRR's four point
constraints hold the platform in its plane with one redundant out-of-plane row), the five-bar has
no platform body (its limbs' tips are connected at the pin), the Delta's limbs are welded (a ball at
the wrist U would free the platform orientation).

(a) Inverse dynamics. At seapkm's state (limb q, dq, d2q; platform pose, twist, dV_p; with SEA also
    q_m, dq_m, d2q_m) MuJoCo's own equations M qacc + bias - qfrc_passive = B u + J^T lambda (M from
    mj_fullM, bias = qfrc_bias, J = efc_J of the closure constraints, no soft-constraint solver) are
    reduced to the motions the loops allow (Z = null(J) by SVD, robust to redundant rows: Z^T B u =
    Z^T rhs, MuJoCo's J_IK^T u = b) and solved for the (weighted) minimum-norm u -- the unique u when
    n_a equals the mobility. Both sides are exact rigid-body dynamics of the same mechanism in double
    precision: measured <= 4e-14 relative to max|u| on every example (the rigid export has no
    stand-in masses). Tolerance 1e-10 (the issue asks for <= 1e-9): x1e3 margin for other platforms
    and compilers, while a modelling error (a COM, an inertia, a sign, a velocity convention, a wrong
    choice among the redundant solutions) gives 1e-3 or more. seapkm's own u must satisfy MuJoCo's
    equations (residual of the full system with the best lambda) to 1e-12 of max|rhs|: for the
    redundant model that is J_IK^T u = b checked in MuJoCo's coordinates. SEA export: tau, exact but
    for the motor bodies' stand-in mass (massless_mass, added to M_m): measured <= 4.7e-8 relative
    with the default 1e-9 kg (Delta, M_m = 0.05) and 1000x less with 1e-12 kg; tolerance 1e-10 at
    1e-12 kg, and the disagreement must shrink > 100x from 1e-9 kg to 1e-12 kg (it is the stand-in's).
(b) Forward simulation. MuJoCo (RK4, dt = 2.5e-4 s, nearly hard closure constraints) starts from
    seapkm's state at t0 and is driven open loop by seapkm's u(t) (tau with SEA) sampled at the
    middle of each step, for 0.5 s. Measured: <= 2.5e-7 m and <= 6.7e-7 rad from the reference on
    every example, rigid and SEA; tolerances 5e-6 m and 2e-5 rad (x20). Actuator 1's force +1% makes
    the platform leave the reference by 6e-4 .. 3e-2 m: we require > 1000x the nominal error and
    > 2e-4 m, so the test fails if seapkm's u were wrong by 1% (for the redundant model too: +1% on
    one actuator is not an internal-force change). The five-bar's end pin has no orientation (free
    and massless): position only; the Delta's platform cannot turn, so its rotation error is only
    checked to stay small.
Runtime: about 5 s on one core.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import seapkm
from mujoco_references import (
    compile_mjcf,
    equality_jacobian,
    mujoco_inverse_forces,
    null_space,
    simulate_open_loop,
)
from seapkm.cli import main as cli_main
from test_report import mixed_planar_spec
from seapkm.mjcf import actuator_labels, closure_plan

# id: model, trajectory, start of the forward simulation (s), expected closure plan
EXAMPLES = {
    "torso": ("recupera_torso", "torso_sinusoid", 0.0, (True, ["connect"] * 6, [3] * 6)),
    "planar_3rrr": ("planar_3rrr", "planar_3rrr_circle", 0.0, (True, ["connect"] * 3, [2] * 3)),
    "five_bar": ("five_bar", "five_bar_circle", 0.0, (False, ["connect"] * 2, [2] * 2)),
    "delta_3ruu": ("delta_3ruu", "delta_pick", 0.1, (True, ["weld"] * 3, [5] * 3)),
    "planar_4rrr_redundant": ("planar_4rrr_redundant", "planar_4rrr_circle", 0.0, (True, ["connect"] * 4, [2] * 4)),
    # test_report's mixed planar model: two prismatic actuators on one limb, a passive limb
    "mixed": (None, "planar_3rrr_circle", 0.0, (True, ["connect"] * 3, [2] * 3)),
}
IDS = list(EXAMPLES)
U_REL = 1e-10  # (a) rigid export: roundoff
TAU_REL = 1e-10  # (a) SEA export with 1e-12 kg motor stand-ins
RESIDUAL = 1e-12  # (a) equations solved / satisfied, relative to max|rhs|
GAP = 1e-10  # closure sites at seapkm's state: position (m), velocity (m/s); acceleration 1e3 x
HORIZON, DT = 0.5, 2.5e-4  # (b)
POS_TOL, ROT_TOL = 5e-6, 2e-5  # (b) m, rad
DETECT_RATIO, DETECT_MIN = 1e3, 2e-4  # (b) +1 % on actuator 1: error ratio and minimum (m)


@pytest.fixture(scope="module", params=IDS)
def example(request, tmp_path_factory):
    model_name, traj_name, t0, plan = EXAMPLES[request.param]
    root = request.config.rootpath / "examples"
    if model_name is None:
        path = tmp_path_factory.mktemp("mixed") / "mixed.yaml"
        seapkm.model_from_dict(mixed_planar_spec()).save(str(path))
    else:
        path = root / "models" / f"{model_name}.yaml"
    model = seapkm.load_model(str(path))
    traj = seapkm.load_trajectory(str(root / "trajectories" / f"{traj_name}.yaml"))
    return request.param, model, traj, t0, plan


def _relative(a, b) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize("sea", [False, True], ids=["rigid", "sea"])
def test_export_of_every_example(example, sea, tmp_path, capsys):
    name, model, _, _, (platform_body, kinds, keep) = example
    assert closure_plan(model) == {"platform_body": platform_body, "kinds": kinds, "keep": keep}
    path = tmp_path / f"{name}.xml"
    argv = ["export-mjcf", str(model.source), "--out", str(path)] + (["--sea"] if sea else [])
    assert cli_main(argv) == 0, capsys.readouterr().err
    mj_model = mujoco.MjModel.from_xml_path(str(path))
    n_a = model.n_actuators
    nv = sum(keep) + 6 * platform_body + n_a * sea
    assert (mj_model.nv, mj_model.neq, mj_model.nu) == (nv, model.n_limbs - (not platform_body), n_a)
    assert (mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "platform") >= 0) == platform_body
    # every kept seapkm joint is a MuJoCo joint of the same name; the actuators drive the actuated ones
    for l, limb in enumerate(model.limb_names):
        for k in range(model.limb_joint_counts[l]):
            jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, f"{limb}_j{k}")
            assert (jid >= 0) == (k < keep[l]), (limb, k)
    for i, ((l, k), label) in enumerate(zip(model.actuators, actuator_labels(model))):
        joint_name = f"{label}_qm" if sea else f"{model.limb_names[l]}_j{k}"
        joint = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, joint_name)
        assert mj_model.actuator_trnid[i, 0] == joint
        if sea:
            dof = mj_model.jnt_dofadr[joint]
            assert mj_model.dof_armature[dof] == model.motor_inertia[i]
            assert mj_model.dof_damping[dof] == model.motor_damping[i]
            assert mj_model.tendon_stiffness[i] == model.stiffness[i]
            assert abs(mj_model.jnt_axis[joint] @ model.gravity) < 1e-12  # gravity does no work on the motor
    # the rigid export carries exactly the model's mass (merged S/pin bodies, shared platform
    # inertia, no stand-ins); the SEA export adds a 1e-9 kg stand-in per motor body
    assert abs(mj_model.body_mass.sum() - model.total_mass() - 1e-9 * n_a * sea) < 1e-12
    assert np.allclose(mj_model.opt.gravity, model.gravity)
    assert mj_model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    # at home the closed loops leave exactly the task coordinates (and the SEA motors) free
    data = mujoco.MjData(mj_model)
    mujoco.mj_forward(mj_model, data)
    mj_model.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    mujoco.mj_forward(mj_model, data)
    _, rank = null_space(equality_jacobian(mj_model, data))
    assert mj_model.nv - rank == model.task_dof + n_a * sea


def _inverse(model, traj, n, *, sea=False, weights=None, mobility=None, exact=True, **kwargs):
    """Worst relative disagreement of MuJoCo's (weighted minimum-norm) forces with seapkm's over n
    samples. exact: no stand-in masses in the export (seapkm's forces then satisfy MuJoCo's equations
    to rounding)."""
    if mobility is None:
        mobility = model.task_dof + model.n_actuators * sea
    times = np.linspace(0.0, traj.duration, n)
    res = seapkm.solve(model, traj, times=times)
    mj_model, mj_data = compile_mjcf(model, sea=sea, **kwargs)
    ref = res.tau if sea else res.u
    worst = 0.0
    for i in range(n):
        u, info = mujoco_inverse_forces(model, res, i, mj_model, mj_data, sea=sea, u_seapkm=ref[i], weights=weights)
        assert info["gap_pos"] < GAP and info["gap_vel"] < GAP and info["gap_acc"] < 1e3 * GAP, info
        assert info["platform_gap"] < GAP, info
        assert info["mobility"] == mobility, info
        assert info["residual"] < RESIDUAL and info["rne_vs_M"] < RESIDUAL, info
        assert info["efc_vs_mj_jac"] < 1e-10 and info["rank_mj_jac"] == info["constraint_rank"], info
        worst = max(worst, _relative(u, ref[i]))
        if exact and not sea:  # with SEA, the motor stand-ins enter; checked through tau below
            assert info["seapkm_residual"] < RESIDUAL, info
    return worst


def test_u_matches_mujoco_equations_of_motion(example):
    name, model, traj, _, _ = example
    worst = _inverse(model, traj, 9, weights=model.actuator_weights)
    print(f"\n(a) {name}: worst relative u disagreement vs MuJoCo {worst:.2e}")
    assert worst < U_REL


def test_u_matches_mujoco_with_every_limb_welded(example):
    # closure="weld": every joint exported, every limb welded; in the planar models that gives
    # redundant constraint rows (6 per limb, rank 3 L + 3), which the null-space reduction absorbs.
    # The five-bar's massless platform then needs a free body of stand-in mass (1e-12 kg here), whose
    # free rotation about the pin is one more motion; the other examples export no stand-in at all.
    name, model, traj, _, _ = example
    free = len(model.massless_free_directions)
    worst = _inverse(model, traj, 5, weights=model.actuator_weights, closure="weld", massless_mass=1e-12,
                     mobility=model.task_dof + free, exact=free == 0)
    print(f"\n(a) {name}, weld closures: worst relative u disagreement vs MuJoCo {worst:.2e}")
    assert worst < U_REL


def test_tau_matches_mujoco_with_sea_export_and_stand_in_effect_scales(example):
    name, model, traj, _, _ = example
    w9 = _inverse(model, traj, 7, sea=True, massless_mass=1e-9)
    w12 = _inverse(model, traj, 7, sea=True, massless_mass=1e-12)
    print(f"\n(a) SEA {name}: worst relative tau disagreement, motor stand-ins 1e-9 kg {w9:.2e}, 1e-12 kg {w12:.2e}")
    assert w12 < TAU_REL and w9 > 100 * w12


@pytest.mark.parametrize("weights", [None, [1.0, 2.0, 3.0, 4.0]], ids=["unit", "weighted"])
def test_redundant_u_is_the_minimum_norm_solution_of_mujocos_equations(request, weights):
    root = request.config.rootpath / "examples"
    spec = seapkm.load_model(str(root / "models" / "planar_4rrr_redundant.yaml")).to_dict()
    if weights is not None:
        spec["actuators"]["weights"] = weights
    model = seapkm.model_from_dict(spec)
    traj = seapkm.load_trajectory(str(root / "trajectories" / "planar_4rrr_circle.yaml"))
    w = model.actuator_weights
    assert np.allclose(w, 1.0 if weights is None else weights)
    times = np.linspace(0.0, traj.duration, 7)
    res = seapkm.solve(model, traj, times=times)
    mj_model, mj_data = compile_mjcf(model)
    worst = worst_kkt = 0.0
    for i in range(len(times)):
        u, info = mujoco_inverse_forces(model, res, i, mj_model, mj_data, u_seapkm=res.u[i], weights=w)
        assert info["seapkm_residual"] < RESIDUAL and info["seapkm_reduced_residual"] < RESIDUAL, info
        worst = max(worst, _relative(u, res.u[i]))
        # the same minimum by an explicit KKT solve: min u^T W u / 2 s.t. C u = d, with C, d MuJoCo's
        # reduced equations (Z^T B, Z^T rhs) rebuilt here
        M = np.zeros((mj_model.nv, mj_model.nv))
        mujoco.mj_fullM(mj_model, mj_data, M)
        Z, _ = null_space(equality_jacobian(mj_model, mj_data))
        B = np.zeros((mj_model.nv, 4))
        for a in range(4):
            B[mj_model.jnt_dofadr[mj_model.actuator_trnid[a, 0]], a] = 1.0
        C = Z.T @ B
        d = C @ u  # u satisfies MuJoCo's equations (residual checked above)
        K = np.block([[np.diag(w), C.T], [C, np.zeros((3, 3))]])
        u_kkt = np.linalg.solve(K, np.concatenate([np.zeros(4), d]))[:4]
        worst_kkt = max(worst_kkt, _relative(u_kkt, res.u[i]))
        # the solution is not unique (one internal-force direction): the comparison picks the minimum
        n = np.linalg.svd(C)[2][-1]
        assert np.abs(C @ n).max() < 1e-12 and abs(n @ (w * res.u[i])) < 1e-10 * np.abs(res.u[i]).max()
    print(f"\n(a) redundant 4-RRR, weights {weights}: minimum-norm u vs seapkm {worst:.2e} (lstsq), "
          f"{worst_kkt:.2e} (KKT)")
    assert worst < U_REL and worst_kkt < U_REL


@pytest.mark.parametrize("sea", [False, True], ids=["rigid", "sea"])
def test_mujoco_driven_by_seapkm_tracks_and_1pct_error_is_detected(example, sea):
    name, model, traj, t0, _ = example
    _, pe, re, secs = simulate_open_loop(model, traj, t0, HORIZON, DT, sea=sea)
    scale = np.ones(model.n_actuators)
    scale[0] = 1.01
    _, pp, rp, _ = simulate_open_loop(model, traj, t0, HORIZON, DT, sea=sea, scale=scale)
    print(f"\n(b) {name} {'SEA, tau' if sea else 'rigid, u'}, {HORIZON} s from t0 = {t0}: nominal {pe.max():.2e} m, "
          f"{re.max():.2e} rad; actuator 1 +1%: {pp.max():.2e} m, {rp.max():.2e} rad ({secs:.2f} s of MuJoCo)")
    assert pe.max() < POS_TOL and re.max() < ROT_TOL
    assert pp.max() > DETECT_MIN and pp.max() > DETECT_RATIO * pe.max()
