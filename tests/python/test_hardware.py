"""Realism around the controllers (seapkm.hardware): force-limited motors, quantised and noisy
sensors, a plant with other springs and masses, on the planar 3-RRR under the flatness law at
1 kHz (held per tick, as on hardware)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import seapkm
from seapkm.controllers import Reference, make_controller
from seapkm.hardware import HardwareController, perturbed_model
from seapkm.simulate import simulate

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL = seapkm.load_model(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"))
TRAJ = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_figure8.yaml"))
RUN = dict(t0=0.5, duration=0.5, rate=100.0, integrator="rk4", control_rate=1000.0, hold=True)


def flatness(**hw):
    law = make_controller("flatness", Reference(MODEL, TRAJ))  # the defaults: pole 30 1/s, integral action
    return HardwareController(law, **hw) if hw else law


def test_pass_through_wrapper_equals_the_bare_law():
    bare = simulate(MODEL, TRAJ, flatness(), offset=[0.002, -0.001, 0.01], **RUN)
    wrapped = simulate(MODEL, TRAJ, flatness(force_limit=1e6), offset=[0.002, -0.001, 0.01], **RUN)
    assert np.abs(bare.pos_err - wrapped.pos_err).max() < 1e-12


def test_force_limit_saturates_and_is_reported():
    """peak |tau| of the figure-eight is about 1 N m: a 0.6 N m limit is hit, tau stays within it."""
    hw = flatness(force_limit=0.6)
    sim = simulate(MODEL, TRAJ, hw, **RUN)
    assert hw.saturated, "the limit was never hit"
    assert np.abs(sim.tau).max() <= 0.6 + 1e-12
    free = simulate(MODEL, TRAJ, flatness(), **RUN)
    assert np.abs(free.tau).max() > 0.6
    assert sim.pos_err.max() > 10 * free.pos_err.max()  # saturation costs tracking


def test_noise_is_seeded_and_tracking_stays_bounded():
    """2 um on x and 10 urad on q_m, rates differenced at 1 kHz (x 1414): the flatness law, which
    uses dq_m for x^(3), amplifies the rate noise (measured 5.0e-4 m peak); bounded below 2e-3 m."""
    runs = [simulate(MODEL, TRAJ, flatness(noise=2e-6, motor_noise=1e-5, seed=s), **RUN) for s in (1, 1, 2)]
    assert np.array_equal(runs[0].pos_err, runs[1].pos_err)
    assert not np.array_equal(runs[0].pos_err, runs[2].pos_err)
    assert all("lost_at" not in r.info for r in runs)
    assert max(r.pos_err.max() for r in runs) < 2e-3


def test_quantised_encoders_give_errors_of_the_resolution():
    """Steps of 10 um on x and 0.1 mrad on q_m: measured 7.3e-5 m peak (1 um / 10 urad: 5.5e-6 m;
    exact sensors, the law held per 1 ms tick: 1.6e-6 m)."""
    sim = simulate(MODEL, TRAJ, flatness(resolution=1e-5, motor_resolution=1e-4), **RUN)
    fine = simulate(MODEL, TRAJ, flatness(resolution=1e-6, motor_resolution=1e-5), **RUN)
    exact = simulate(MODEL, TRAJ, flatness(), **RUN)
    assert exact.pos_err.max() < fine.pos_err.max() < sim.pos_err.max() < 5e-4


def test_spring_stiffness_errors_in_the_plant():
    """The flatness law reconstructs x^(2), x^(3) from the spring forces K (q_m - theta): a plant
    whose springs differ from the model's shifts that reconstruction. Measured peak errors over
    0.5 s: K x 1.02 on one actuator 4.8e-4 m; x (1.1, 0.9, 1.0) 3.6e-3 m (with 5 % more mass as
    well 3.4e-3 m). Bounds: the 2 % case below 2e-3 m, the 10 % cases still tracking (below
    2e-2 m)."""
    plant = perturbed_model(MODEL, stiffness_scale=[1.02, 1.0, 1.0])
    assert np.allclose(plant.stiffness, MODEL.stiffness * [1.02, 1.0, 1.0])
    small = simulate(MODEL, TRAJ, flatness(), plant_model=plant, **RUN)
    assert "lost_at" not in small.info and small.pos_err.max() < 2e-3
    for mass in (1.0, 1.05):
        plant = perturbed_model(MODEL, mass_scale=mass, stiffness_scale=[1.1, 0.9, 1.0])
        large = simulate(MODEL, TRAJ, flatness(), plant_model=plant, **RUN)
        assert "lost_at" not in large.info and large.pos_err.max() < 2e-2


@pytest.mark.parametrize("kw", [{"force_limit": -1}, {"force_limit": [1, 2]}, {"noise": float("nan")},
                                {"resolution": [1e-5] * 4}])
def test_bad_hardware_parameters_are_named(kw):
    with pytest.raises(ValueError, match=next(iter(kw))):
        flatness(**kw)


def test_cli_simulate_with_hardware_options(tmp_path, capsys):
    from seapkm.cli import main

    args = ["simulate", os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"),
            os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_figure8.yaml"), "--controller", "flatness",
            "--duration", "0.3", "--force-limit", "0.6", "--noise", "2e-6", "--motor-resolution", "1e-4",
            "--stiffness-scale", "1.02", "1", "1", "--seed", "3", "--out", str(tmp_path / "sim")]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "force-limited motors, noisy sensors, quantised encoders" in out and "motor force limit" in out
    assert main(args[:-2] + ["--integrator", "adaptive", "--out", str(tmp_path / "sim2")]) == 2
    assert "need --integrator rk4" in capsys.readouterr().err
