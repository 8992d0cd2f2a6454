"""Actuator forces u against MuJoCo (an independent simulator) on the same Stewart platforms.

The MJCF comes from seapkm.mjcf.to_mjcf (legs as U-P body chains, the platform a free body closed by
<connect> ball constraints at the S centres; see that module's docstring).

(i) Inverse dynamics: at seapkm's state (limb q, dq, d2q; platform pose, twist, dV_p) MuJoCo's own
    equations of motion M qacc + bias = B u + J_eq^T lambda (M from mj_fullM, bias = qfrc_bias,
    J_eq from mj_jac at the S centres; no soft-constraint solver) are solved for (u, lambda) by
    least squares. Both sides are exact rigid-body dynamics of the same mechanism evaluated in double
    precision, so the disagreement is roundoff: measured <= 1.1e-14 relative to max|u| (torso and
    random hexapods). Tolerance 1e-10: x1e4 margin for other platforms/compilers, while any
    modelling error (a COM, an inertia rotation, a sign, the free-joint velocity convention) gives
    1e-3 or more. With weld closures (all S hinges exported, their bodies given 1e-9 kg / 1e-12 kg m^2)
    the tiny masses show: measured ~1.3e-9 relative, tolerance 1e-7; and the disagreement scales
    with the tiny mass (1e-12 kg -> below 1e-11), which is what proves it is their effect.
(ii) Forward simulation: MuJoCo (RK4, dt = 2.5e-4 s, stiff connect constraints) starts from the
    loop-consistent state at t0 and is driven open loop by seapkm's u(t) (at the middle of each
    step). A force-driven platform is open-loop unstable and the input is held over a step (second
    order in dt), so errors grow with time: over 0.5 s the torso platform stays within 1.1e-7 m and
    5.5e-7 rad of seapkm's reference (measured); tolerances 1e-5 m and 5e-5 rad (x100 margin). With
    leg 1's force +1% the error reaches ~1e-2 m: we require it to be > 100x the nominal error and
    > 1e-3 m, so the test fails if seapkm's u were wrong by 1%.
Runtime: about 6-9 s on one core (MuJoCo stepping ~0.5 s per 0.5 s simulated run).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import seapkm
from mujoco_references import (
    compile_mjcf,
    mujoco_inverse_forces,
    random_hexapod,
    random_sinusoid,
    simulate_open_loop,
)
from seapkm.mjcf import closure_kinds, export_mjcf, to_mjcf

TORSO = "examples/models/recupera_torso.yaml"
TORSO_TRAJ = "examples/trajectories/torso_sinusoid.yaml"
U_REL = 1e-10  # (i) connect closures: roundoff (module docstring)
U_REL_WELD = 1e-7  # (i) weld closures: 1e-9 kg stand-ins for the massless S bodies
GAP = 1e-10  # closure sites at seapkm's IK solution: position (m), velocity (m/s), acceleration (m/s^2)
HORIZON, DT = 0.5, 2.5e-4  # (ii)
POS_TOL, ROT_TOL = 1e-5, 5e-5  # (ii) m, rad
RANDOM_SEEDS = (3, 11, 29)


@pytest.fixture(scope="module")
def torso(request):
    root = request.config.rootpath
    return seapkm.load_model(str(root / TORSO)), seapkm.load_trajectory(str(root / TORSO_TRAJ))


def _check_inverse(model, traj, times, closure="auto", tol=U_REL, **kwargs):
    res = seapkm.solve(model, traj, times=times)
    mj_model, mj_data = compile_mjcf(model, closure=closure, **kwargs)
    worst = 0.0
    for i in range(len(times)):
        u, info = mujoco_inverse_forces(model, res, i, mj_model, mj_data, weld=(closure == "weld"))
        # the state handed to MuJoCo closes every loop (checks qpos/qvel/qacc conventions)
        assert info["gap_pos"] < GAP and info["gap_vel"] < GAP and info["gap_acc"] < 1e3 * GAP, info
        assert info["residual"] < 1e-12, info  # the square system is solved exactly
        assert info["rne_vs_M"] < 1e-12, info  # M qacc + bias agrees with MuJoCo's own RNE
        rel = float(np.abs(u - res.u[i]).max() / np.abs(res.u[i]).max())
        worst = max(worst, rel)
    assert worst < tol, f"worst relative u disagreement {worst:.3e} (tolerance {tol:g})"
    return worst


def test_export_closes_every_leg_with_a_connect_at_the_S_centre(torso, tmp_path):
    model, _ = torso
    assert closure_kinds(model) == ["connect"] * 6
    path = tmp_path / "torso.xml"
    export_mjcf(model, str(path))
    mj_model = mujoco.MjModel.from_xml_path(str(path))
    # 6 free-platform dofs + 6 legs x (U: 2 hinges, P: 1 slide); 6 ball constraints; 6 motors
    assert (mj_model.nv, mj_model.neq, mj_model.nu) == (24, 6, 6)
    assert np.all(mj_model.eq_type == mujoco.mjtEq.mjEQ_CONNECT)
    # same total mass (no S bodies dropped with mass)
    assert abs(mj_model.body_mass.sum() - model.total_mass()) < 1e-12
    assert np.allclose(mj_model.opt.gravity, model.gravity)
    assert mj_model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_u_matches_mujoco_equations_of_motion_torso(torso):
    model, traj = torso
    worst = _check_inverse(model, traj, np.linspace(0.0, traj.duration, 13))
    print(f"\n(i) torso: worst relative u disagreement vs MuJoCo {worst:.2e}")


@pytest.mark.parametrize("seed", RANDOM_SEEDS)
def test_u_matches_mujoco_equations_of_motion_random_hexapods(seed):
    model = random_hexapod(seed)
    traj = random_sinusoid(seed)
    worst = _check_inverse(model, traj, np.linspace(0.0, traj.duration, 9))
    print(f"\n(i) random hexapod {seed}: worst relative u disagreement {worst:.2e}")


def test_u_matches_mujoco_with_a_massless_U_cross():
    # a massless body inside the exported chain gets MuJoCo's stand-in mass: still agreement
    model = random_hexapod(5, ucross_mass=0.0, ucross_inertia=0.0)
    traj = random_sinusoid(5)
    worst = _check_inverse(model, traj, np.linspace(0.0, traj.duration, 5), tol=U_REL_WELD)
    print(f"\n(i) massless U cross: worst relative u disagreement {worst:.2e}")


def test_u_matches_mujoco_when_the_last_S_body_has_mass():
    # the last S body moves rigidly with the platform: the export merges its mass into the platform
    model = random_hexapod(7)
    spec = model.to_dict()
    rng = np.random.default_rng(7)
    for limb in spec["limbs"]:
        centre = np.asarray(limb["joints"][5]["point"], float)
        limb["bodies"][5] = {"mass": 0.3, "com": (centre + rng.uniform(-0.03, 0.03, 3)).tolist(),
                             "inertia": (1e-4 * np.eye(3) + 2e-5 * np.diag(rng.uniform(0, 1, 3))).tolist()}
    model = seapkm.model_from_dict(spec)
    assert closure_kinds(model) == ["connect"] * 6
    worst = _check_inverse(model, random_sinusoid(7), np.linspace(0.0, 2.0, 5))
    print(f"\n(i) massive last S body (merged into the platform): worst relative u disagreement {worst:.2e}")


def test_u_matches_mujoco_with_weld_closures_and_tiny_mass_effect_scales(torso):
    model, traj = torso
    times = np.linspace(0.0, traj.duration, 5)
    w9 = _check_inverse(model, traj, times, closure="weld", tol=U_REL_WELD, massless_mass=1e-9)
    w12 = _check_inverse(model, traj, times, closure="weld", tol=U_REL_WELD, massless_mass=1e-12)
    print(f"\n(i) weld closures: stand-in mass 1e-9 kg -> {w9:.2e}, 1e-12 kg -> {w12:.2e}")
    # the disagreement is the stand-in masses' inertial/gravity force: 1000x less mass, >100x less error
    assert w12 < 1e-11 and w9 > 100 * w12


def test_mujoco_driven_by_u_tracks_the_platform_trajectory_and_1pct_error_is_detected(torso):
    model, traj = torso
    t, pe, re, secs = simulate_open_loop(model, traj, 0.0, HORIZON, DT)
    scale = np.ones(6)
    scale[0] = 1.01
    _, pp, rp, _ = simulate_open_loop(model, traj, 0.0, HORIZON, DT, scale=scale)
    print(f"\n(ii) torso, {HORIZON} s, dt {DT}: nominal max error {pe.max():.2e} m, {re.max():.2e} rad; "
          f"leg 1 +1%: {pp.max():.2e} m, {rp.max():.2e} rad ({secs:.2f} s of MuJoCo per run)")
    assert pe.max() < POS_TOL and re.max() < ROT_TOL
    assert pp.max() > 1e-3 and pp.max() > 100 * pe.max() and rp.max() > 100 * re.max()


@pytest.mark.parametrize("seed", RANDOM_SEEDS[:1])
def test_mujoco_driven_by_u_tracks_a_random_hexapod_and_1pct_error_is_detected(seed):
    model = random_hexapod(seed)
    traj = random_sinusoid(seed)
    _, pe, re, _ = simulate_open_loop(model, traj, 0.3, HORIZON, DT)
    _, pp, rp, _ = simulate_open_loop(model, traj, 0.3, HORIZON, DT, scale=np.full(6, 1.01))
    print(f"\n(ii) random hexapod {seed}: nominal {pe.max():.2e} m, {re.max():.2e} rad; "
          f"all legs +1%: {pp.max():.2e} m, {rp.max():.2e} rad")
    assert pe.max() < POS_TOL and re.max() < ROT_TOL
    assert pp.max() > 1e-3 and pp.max() > 100 * pe.max()


def test_export_rejects_bad_options(torso):
    model, _ = torso
    with pytest.raises(ValueError, match="closure"):
        to_mjcf(model, closure="ball")
    with pytest.raises(ValueError, match="massless_mass"):
        to_mjcf(model, massless_mass=0.0)
