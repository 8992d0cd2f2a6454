"""The paper's second example end to end (issue 10): the planar 3-RRR with SEAs on its figure-eight
under the controllers, 3 s at a 1 kHz control rate (C++ RK4), plant masses 5 % heavier than the
controllers' model and an initial offset of (2 mm, -1 mm, 0.01 rad) for the feedback laws.

Measured (position error, m):
- flatness (poles at -30 1/s, integral action): settles from 2.2e-3 to at most 1.6e-4 over the
  last 1.5 s (RMS 1.1e-4); with sensor noise (2 um, 10 urad, seeded) at most 6.6e-4 (RMS 3.3e-4);
- PD on the motors at the same 30 rad/s bandwidth: at most 4.7e-4 over the last 1.5 s (RMS
  4.1e-4), three to four times the flatness law's;
- the rigid-body feed-forward (springs ignored), exact model, exact start: oscillates off the
  track and is lost (error above 5 cm) at 2.5 s, while the SEA feed-forward tracks to 1.2e-8.
Margins: flatness below 3e-4 late, PD at least twice the flatness RMS, rigid lost before 3 s, SEA
feed-forward below 1e-6, noisy flatness bounded by 2e-3 late.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import seapkm
from seapkm.controllers import Reference, make_controller
from seapkm.hardware import HardwareController
from seapkm.simulate import scaled_model, simulate

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL = seapkm.load_model(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"))
TRAJ = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_figure8.yaml"))
PLANT = scaled_model(MODEL, 1.05)
OFFSET = [0.002, -0.001, 0.01]


def late(sim):
    e = sim.pos_err
    return e[len(e) // 2:]


@pytest.fixture(scope="module")
def runs():
    kw = dict(duration=3.0, rate=100.0)
    return {
        "flatness": simulate(MODEL, TRAJ, "flatness", plant_model=PLANT, offset=OFFSET, **kw),
        "pd": simulate(MODEL, TRAJ, "pd", plant_model=PLANT, offset=OFFSET, **kw),
        "rigid": simulate(MODEL, TRAJ, "rigid-feedforward", **kw),
        "sea": simulate(MODEL, TRAJ, "sea-feedforward", **kw),
    }


def test_flatness_settles_under_a_mass_error_and_an_offset(runs):
    sim = runs["flatness"]
    assert sim.pos_err[0] > 2e-3 and "lost_at" not in sim.info
    assert late(sim).max() < 3e-4


def test_pd_at_the_same_bandwidth_is_visibly_worse(runs):
    rms = {k: np.sqrt(np.mean(late(runs[k]) ** 2)) for k in ("flatness", "pd")}
    assert rms["pd"] > 2.0 * rms["flatness"], rms


def test_rigid_feedforward_loses_the_track_while_sea_feedforward_holds_it(runs):
    assert "lost_at" in runs["rigid"].info and runs["rigid"].info["lost_at"] < 3.0
    assert runs["sea"].pos_err.max() < 1e-6


def test_flatness_with_noisy_sensors_stays_bounded():
    law = make_controller("flatness", Reference(MODEL, TRAJ))
    hw = HardwareController(law, noise=2e-6, motor_noise=1e-5, seed=11)
    sim = simulate(MODEL, TRAJ, hw, plant_model=PLANT, offset=OFFSET, duration=3.0, rate=100.0, hold=True)
    assert "lost_at" not in sim.info
    assert late(sim).max() < 2e-3
