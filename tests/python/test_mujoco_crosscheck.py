"""Hexapod-specific MuJoCo cross-checks of u (the example models, the torso among them, are checked by
the parametrised set in test_mujoco_general.py).

The MJCF comes from seapkm.mjcf.to_mjcf (legs as U-P body chains, the platform a free body closed by
<connect> ball constraints at the S centres; see that module's docstring).

Inverse dynamics: at seapkm's state (limb q, dq, d2q; platform pose, twist, dV_p) MuJoCo's own
equations of motion M qacc + bias = B u + J^T lambda (M from mj_fullM, bias = qfrc_bias, J = efc_J
of the closure constraints; no soft-constraint solver) are solved for u (mujoco_references). Both
sides are exact rigid-body dynamics of the same mechanism evaluated in double precision, so the
disagreement is roundoff: measured <= 1.1e-14 relative to max|u| (random hexapods). Tolerance
1e-10: x1e4 margin for other platforms/compilers, while any modelling error (a COM, an inertia
rotation, a sign, the free-joint velocity convention) gives 1e-3 or more.
- A massless U cross is not exported as a body (its joint moves to the cylinder body): exact too.
- With weld closures (every S hinge exported, the massless S bodies merged into the last one, which
  takes a share of the platform inertia) exact too, whatever the stand-in mass.
- A massless rod (the last kept body before the connect) does need MuJoCo's stand-in mass
  (massless_mass): measured 8e-10 relative with 1e-9 kg, and 1000x less with 1e-12 kg, which is what
  proves the disagreement is the stand-in's.
Forward simulation: MuJoCo (RK4, dt = 2.5e-4 s) driven open loop by seapkm's u on a random hexapod
tracks within 1e-5 m / 5e-5 rad over 0.5 s; all legs +1% gives > 1e-3 m.
Runtime: about 3 s on one core.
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
from seapkm.mjcf import closure_kinds, closure_plan, export_mjcf, to_mjcf

TORSO = "examples/models/recupera_torso.yaml"
TORSO_TRAJ = "examples/trajectories/torso_sinusoid.yaml"
U_REL = 1e-10  # roundoff (module docstring)
U_REL_STAND_IN = 1e-8  # a 1e-9 kg stand-in for a massless rod
GAP = 1e-10  # closure sites at seapkm's IK solution: position (m), velocity (m/s), acceleration (m/s^2)
HORIZON, DT = 0.5, 2.5e-4
POS_TOL, ROT_TOL = 1e-5, 5e-5  # m, rad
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
        u, info = mujoco_inverse_forces(model, res, i, mj_model, mj_data)
        # the state handed to MuJoCo closes every loop (checks qpos/qvel/qacc conventions)
        assert info["gap_pos"] < GAP and info["gap_vel"] < GAP and info["gap_acc"] < 1e3 * GAP, info
        assert info["mobility"] == 6 and info["residual"] < 1e-12, info  # exactly solvable
        assert info["rne_vs_M"] < 1e-12, info  # M qacc + bias agrees with MuJoCo's own RNE
        rel = float(np.abs(u - res.u[i]).max() / np.abs(res.u[i]).max())
        worst = max(worst, rel)
    assert worst < tol, f"worst relative u disagreement {worst:.3e} (tolerance {tol:g})"
    return worst


def test_export_closes_every_leg_with_a_connect_at_the_S_centre(torso, tmp_path):
    model, _ = torso
    assert closure_kinds(model) == ["connect"] * 6
    assert closure_plan(model) == {"platform_body": True, "kinds": ["connect"] * 6, "keep": [3] * 6}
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


@pytest.mark.parametrize("seed", RANDOM_SEEDS)
def test_u_matches_mujoco_equations_of_motion_random_hexapods(seed):
    model = random_hexapod(seed)
    traj = random_sinusoid(seed)
    worst = _check_inverse(model, traj, np.linspace(0.0, traj.duration, 9))
    print(f"\n(i) random hexapod {seed}: worst relative u disagreement {worst:.2e}")


def test_u_matches_mujoco_with_a_massless_U_cross():
    # the massless U cross is no MuJoCo body: its hinge goes on the cylinder body, no stand-in mass
    model = random_hexapod(5, ucross_mass=0.0, ucross_inertia=0.0)
    mj_model, _ = compile_mjcf(model)
    assert mj_model.nbody == 1 + 6 * 2 + 1  # world, 6 x (cylinder, rod), platform
    worst = _check_inverse(model, random_sinusoid(5), np.linspace(0.0, 2.0, 5))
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


def test_u_matches_mujoco_with_weld_closures_whatever_the_stand_in_mass(torso):
    model, traj = torso
    times = np.linspace(0.0, traj.duration, 5)
    mj_model, _ = compile_mjcf(model, closure="weld")
    assert np.all(mj_model.eq_type == mujoco.mjtEq.mjEQ_WELD) and mj_model.nv == 6 + 6 * 6
    # the massless S bodies merged into the last one, which carries 1/7 of the platform (exact)
    assert abs(mj_model.body_mass.sum() - model.total_mass()) < 1e-12
    w9 = _check_inverse(model, traj, times, closure="weld", massless_mass=1e-9)
    w12 = _check_inverse(model, traj, times, closure="weld", massless_mass=1e-12)
    print(f"\n(i) weld closures: stand-in mass 1e-9 kg -> {w9:.2e}, 1e-12 kg -> {w12:.2e}")


def test_a_stand_in_mass_shows_and_scales_with_its_size():
    # a massless rod is the last kept body before the connect: it needs MuJoCo's stand-in mass
    model = random_hexapod(13, rod_mass=0.0)
    traj = random_sinusoid(13)
    times = np.linspace(0.0, traj.duration, 5)
    w9 = _check_inverse(model, traj, times, tol=U_REL_STAND_IN, massless_mass=1e-9)
    w12 = _check_inverse(model, traj, times, tol=U_REL_STAND_IN, massless_mass=1e-12)
    print(f"\n(i) massless rods: stand-in mass 1e-9 kg -> {w9:.2e}, 1e-12 kg -> {w12:.2e}")
    # the disagreement is the stand-ins' inertial/gravity force: 1000x less mass, >100x less error
    assert w12 < 1e-11 and w9 > 100 * w12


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
