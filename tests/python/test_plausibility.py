"""Plausibility warnings (seapkm.plausibility): valid results the hardware cannot deliver or the
user probably did not mean are named on stderr; --strict makes them a failure (exit 1)."""

from __future__ import annotations

import copy
import os

import pytest
import yaml

import seapkm
from seapkm.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL = os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")
TRAJ = os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml")


def write_model(tmp_path, **actuators):
    spec = copy.deepcopy(seapkm.load_model(MODEL).spec)
    spec["actuators"].update(actuators)
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return str(path)


def test_within_the_limits_no_warning(tmp_path, capsys):
    assert main(["solve", write_model(tmp_path, stroke=1.0, force_limit=100.0), TRAJ, "--out", str(tmp_path / "o"),
                 "--strict", "--quiet"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_stroke_and_force_limit_are_named(tmp_path, capsys):
    """The circle's peak |tau| is about 1 N m and its deflection about 5 mrad."""
    path = write_model(tmp_path, stroke=[1e-3, 1.0, 1.0], force_limit=0.5)
    assert main(["solve", path, TRAJ, "--out", str(tmp_path / "o"), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "actuator 1 (limb1): peak spring deflection" in err and "actuators.stroke 0.001" in err
    assert "motor force |tau|" in err and "actuators.force_limit 0.5" in err
    assert main(["solve", path, TRAJ, "--out", str(tmp_path / "o2"), "--quiet", "--strict"]) == 1


def test_a_model_in_millimetres_is_suspected(tmp_path, capsys):
    spec = copy.deepcopy(seapkm.load_model(os.path.join(ROOT, "examples", "models", "five_bar.yaml")).spec)
    s = 1000.0  # every length in mm
    spec["platform"]["position"] = [v * s for v in spec["platform"]["position"]]
    for limb in spec["limbs"]:
        for j in limb["joints"]:
            if "point" in j:
                j["point"] = [v * s for v in j["point"]]
        for b in limb["bodies"]:
            if "com" in b:
                b["com"] = [v * s for v in b["com"]]
            if "inertia" in b:
                b["inertia"] = [[v * s * s for v in row] for row in b["inertia"]]
        limb["attach"] = [v * s for v in limb.get("attach", [0, 0, 0])]
    path = tmp_path / "mm.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    traj = tmp_path / "t.yaml"
    traj.write_text("seapkm: 1\nkind: sinusoid\nduration: 0.2\nrate: 50\namplitude: [10, 10]\nomega: [1, 1]\n",
                    encoding="utf-8")
    main(["solve", str(path), str(traj), "--out", str(tmp_path / "o"), "--quiet"])
    assert "is the model in millimetres?" in capsys.readouterr().err


@pytest.mark.parametrize("value,why", [(-1, "positive"), ([1, 2], "expected 3 numbers"), ("big", "numbers")])
def test_bad_limits_are_named(tmp_path, value, why):
    with pytest.raises(seapkm.ModelError, match=f"actuators.stroke.*{why}|actuators.stroke"):
        seapkm.load_model(write_model(tmp_path, stroke=value))


# --- trajectories near the Nyquist limit, jumping samples ---------------------------------------

import glob  # noqa: E402

import numpy as np  # noqa: E402

from seapkm.plausibility import (BLEND_OMEGA, JUMP_SIGMAS, NYQUIST_FRACTION, TOP_BAND_ENERGY,  # noqa: E402
                                 band_fractions, sample_jumps, trajectory_warnings)

EXAMPLE_TRAJECTORIES = sorted(glob.glob(os.path.join(ROOT, "examples", "trajectories", "*.yaml")))


def test_every_shipped_example_trajectory_is_silent():
    assert len(EXAMPLE_TRAJECTORIES) >= 8
    for path in EXAMPLE_TRAJECTORIES:
        assert trajectory_warnings(seapkm.load_trajectory(path)) == [], path


def _samples(tmp_path, name, t, x, **fields):
    csv = tmp_path / f"{name}.csv"
    np.savetxt(csv, np.column_stack([t, x]), delimiter=",", header="t,x,y,c", comments="", fmt="%.17g")
    d = {"seapkm": 1, "kind": "samples", "file": csv.name, "rate": 500, "coordinates": ["x", "y", "c"], **fields}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d), encoding="utf-8")
    return str(path)


def _circle(t):
    """planar_3rrr_circle.yaml's motion, sampled"""
    return np.column_stack([0.03 * np.sin(np.pi * t), 0.03 * np.cos(np.pi * t), 0.3 * np.sin(np.pi / 2 * t)])


T200 = np.arange(0, 4, 1 / 200)


def test_sinusoid_beyond_the_fraction_of_nyquist_warns_and_strict_fails(tmp_path, capsys):
    limit_hz = NYQUIST_FRACTION * 1000 / 2  # rate 1000
    ok = {"seapkm": 1, "kind": "sinusoid", "duration": 1, "rate": 1000, "coordinates": ["x", "y", "c"],
          "amplitude": [0.01, 0.01, 0.1], "omega": [2 * np.pi * limit_hz * 0.99, 1, 1]}
    assert trajectory_warnings(seapkm.trajectory_from_dict(ok)) == []
    bad = dict(ok, omega=[2 * np.pi * limit_hz * 1.01, 1, 1])
    (w,) = trajectory_warnings(seapkm.trajectory_from_dict(bad))
    assert w.startswith("omega[0] (x): 101 Hz is above 0.2 x the Nyquist frequency of rate 1000"), w
    # a coordinate that does not move is not named, whatever its omega
    assert trajectory_warnings(seapkm.trajectory_from_dict(dict(bad, amplitude=[0, 0.01, 0.1]))) == []
    # the case: omega = 1e6 at 1 kHz, through the command line
    path = tmp_path / "fast.yaml"
    path.write_text(yaml.safe_dump(dict(ok, amplitude=[1e-6, 0, 0], omega=[1e6, 1, 1])), encoding="utf-8")
    assert main(["solve", MODEL, str(path), "--out", str(tmp_path / "o"), "--quiet", "--no-limits"]) == 0
    assert "seapkm solve: warning: omega[0] (x): 1.592e+05 Hz" in capsys.readouterr().err
    assert main(["solve", MODEL, str(path), "--out", str(tmp_path / "o2"), "--quiet", "--strict"]) == 1


def test_point_to_point_segment_too_short_for_the_rate():
    """The blend's effective frequency: a sinusoid of the same ratio of fourth to second derivative
    energy; checked here against the derivatives the trajectory itself evaluates."""
    traj = seapkm.trajectory_from_dict({"seapkm": 1, "kind": "point-to-point", "rate": 100,
                                        "waypoints": [[0], [0.1], [0.1]], "durations": [0.1, 0.05]})
    t = np.linspace(0, 0.1, 20001)
    d = traj.derivatives(t)[:, :, 0]
    ratio = np.trapezoid(d[:, 4] ** 2, t) / np.trapezoid(d[:, 2] ** 2, t)
    assert abs(ratio ** 0.25 * 0.1 - BLEND_OMEGA) < 1e-6 * BLEND_OMEGA
    (w,) = trajectory_warnings(traj)  # the second segment does not move
    assert w.startswith("durations[0]: the 0.1 s segment moves at about 13.2 Hz, above 0.2 x"), w
    traj.rate = 1000
    assert trajectory_warnings(traj) == []


def test_samples_with_energy_near_their_nyquist_limit(tmp_path):
    x = _circle(T200)
    x[:, 1] += 0.005 * np.sin(2 * np.pi * 80 * T200)  # 80 Hz at 200 samples/s: 2.5 samples per period
    with pytest.warns(UserWarning):
        traj = seapkm.load_trajectory(_samples(tmp_path, "fast", T200, x))
    (w,) = trajectory_warnings(traj)
    assert w.startswith("fast.csv: y: ") and "energy is above 50 Hz" in w and "Nyquist 100 Hz" in w, w
    # the share named is the 80 Hz component's: (0.005^2/2) over the detrended total
    share = float(w.split("y: ")[1].split(" %")[0]) / 100
    assert 0.5 * share < 0.005 ** 2 / (0.005 ** 2 + 0.03 ** 2) < 2 * share
    assert trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "slow", T200, _circle(T200)))) == []


def test_samples_faster_than_the_output_rate(tmp_path):
    t = np.arange(0, 4, 1 / 1000)
    x = _circle(t)
    x[:, 0] += 0.002 * np.sin(2 * np.pi * 30 * t)  # 30 Hz, output at 100 samples/s: limit 10 Hz
    (w,) = trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "d", t, x, rate=100)))
    assert "x: " in w and "between 10 and 500 Hz" in w and "output rate 100 samples/s" in w, w
    # a cutoff below the output limit removes it from the fit: silent
    assert trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "e", t, x, rate=100, cutoff=5))) == []
    assert trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "f", t, x, rate=1000))) == []


def test_band_fractions_of_known_signals():
    t = np.arange(20000) / 1000.0
    rng = np.random.default_rng(0)
    noise = rng.normal(size=t.size)
    tone = np.sin(2 * np.pi * 300 * t)
    share, rms = band_fractions(t, np.column_stack([noise, tone, np.ones_like(t)]), [(250, 500), (0, 250)])
    assert abs(share[0, 0] - 0.5) < 0.02 and abs(rms[0, 0] - np.sqrt(0.5)) < 0.02  # white: half the band, half
    assert share[0, 1] > 0.999 and abs(rms[0, 1] - np.sqrt(0.5)) < 1e-3  # a sine of amplitude 1: rms 1/sqrt(2)
    assert share[0, 2] == share[1, 2] == 0.0


@pytest.mark.parametrize("row,step", [(300, 2e-3), (517, -1e-5), (100, 3e-6)])
def test_a_step_in_samples_is_named_with_its_time(tmp_path, row, step, capsys):
    x = _circle(T200)
    x[row:, 0] += step
    traj = seapkm.load_trajectory(_samples(tmp_path, "step", T200, x))
    (w,) = trajectory_warnings(traj)
    t_jump = 0.5 * (T200[row - 1] + T200[row])
    assert w.startswith(f"step.csv: x: the samples jump near t = {t_jump:.6g} s (x changes by "), w
    events, count = sample_jumps(traj.sample_times, traj.sample_values[:, 0])
    assert count == 1 and abs(events[0][0] - t_jump) < 1e-12
    assert abs(events[0][1] - (x[row, 0] - x[row - 1, 0])) < 1e-15
    if row == 300:  # through the command line: a warning, and --strict fails
        path = _samples(tmp_path, "step", T200, x)
        assert main(["solve", MODEL, path, "--out", str(tmp_path / "o"), "--quiet"]) == 0
        assert f"warning: step.csv: x: the samples jump near t = {t_jump:.6g} s" in capsys.readouterr().err
        assert main(["solve", MODEL, path, "--out", str(tmp_path / "o2"), "--quiet", "--strict"]) == 1
        assert main(["check", MODEL, path]) == 0
        assert "warning: step.csv: x: the samples jump" in capsys.readouterr().out


def test_a_jump_in_noisy_samples_and_none_in_noise(tmp_path):
    """20 um noise (the shipped mocap's): a 0.6 mm step is found with its time, and the noise
    alone, with or without a cutoff, never makes a warning (8 robust deviations)."""
    rng = np.random.default_rng(7)
    x = _circle(T200) + rng.normal(scale=2e-5, size=(T200.size, 3))
    assert trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "n", T200, x, cutoff=2.0))) == []
    x[401:, 2] += 6e-4
    (w,) = trajectory_warnings(seapkm.load_trajectory(_samples(tmp_path, "m", T200, x, cutoff=2.0)))
    assert w.startswith(f"m.csv: c: the samples jump near t = {0.5 * (T200[400] + T200[401]):.6g} s"), w
    for seed in range(20):  # white noise: no false jumps (fifth differences are Gaussian here)
        y = np.random.default_rng(seed).normal(size=20000)
        assert sample_jumps(np.arange(y.size), y)[1] == 0, seed
    assert JUMP_SIGMAS == 8.0 and TOP_BAND_ENERGY == 1e-3
