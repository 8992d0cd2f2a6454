"""The report: results.csv read back, the animation geometry, the PNG plots and report.html's
self-containment (the browser test is test_report_browser.py), for the torso and for every example
model (any PKM: the limbs drawn as chains of joint points must close at the platform). Runtime
about 12 s (the plots)."""

from __future__ import annotations

import io
import json
import os
import re

import numpy as np
import pytest

import seapkm
from pkm_references import torso_model, torso_sinusoid
from seapkm.plots import PLOT_FILES, actuator_color
from seapkm.report import animation_geometry, platform_poses, read_results, write_report


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """The torso model along 3 s of the all-axes sinusoid at 100 Hz, written and read back."""
    folder = str(tmp_path_factory.mktemp("report"))
    model = torso_model()
    results = seapkm.solve(model, torso_sinusoid(3.0))
    results.to_csv(os.path.join(folder, "results.csv"))
    table = read_results(os.path.join(folder, "results.csv"), model)
    return folder, model, results, table


@pytest.fixture(scope="module")
def written(solved):
    folder, model, results, table = solved
    write_report(folder, table, model)
    return folder


def test_results_csv_reads_back_the_solver_arrays(solved):
    # %.17g in the file round-trips doubles exactly
    _, _, r, table = solved
    assert np.array_equal(table.t, r.t)
    assert np.array_equal(table.task, r.x[:, 0, :])
    for key in ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau", "limb_condition"):
        assert np.array_equal(getattr(table, key), getattr(r, key)), key
    assert np.array_equal(table.actuation_condition, r.actuation_condition)
    # deflection is rebuilt as qm - theta: equal to the solver's to rounding (1e-15 m on 1e-4 m)
    assert np.max(np.abs(table.deflection - r.deflection)) < 1e-12


def test_pose_from_task_coordinates_equals_the_solver_platform_pose(solved):
    # the animation rebuilds the platform pose from the CSV; the solver's own pose is the truth
    # (tolerance 1e-12: both are a few products of rotation matrices in double precision)
    _, model, r, table = solved
    T = platform_poses(model, table.task)
    assert np.max(np.abs(T - r.platform_pose)) < 1e-12


def test_animated_leg_lengths_are_home_length_plus_theta(solved):
    # distance between the drawn base and platform anchors against the actuated coordinate
    # from the solver (UPS legs: theta is the leg extension from home); 1e-10 m
    _, model, r, table = solved
    geo = animation_geometry(model, table.task)
    drawn = np.linalg.norm(geo["platform"] - geo["base"][None], axis=2)
    home = np.linalg.norm(animation_geometry(model, np.zeros((1, 6)))["platform"][0] - geo["base"], axis=1)
    assert np.max(np.abs(drawn - (home[None] + r.theta))) < 1e-10
    assert np.max(np.abs(table.leg_lengths(model) - drawn)) < 1e-10


def test_every_plot_is_a_non_blank_png(written):
    import matplotlib.image as mpimg

    for name in PLOT_FILES:
        path = os.path.join(written, name)
        assert os.path.getsize(path) > 20_000, name
        img = mpimg.imread(path)
        assert img.shape[0] > 300 and img.shape[1] > 600, name
        # a uniform or nearly empty image has a tiny spread of grey levels
        assert img[..., :3].std() > 0.05, name


def _colors(img):
    """The set of colours of an image as 0xRRGGBB integers."""
    q = np.round(img[..., :3] * 255).astype(np.int64).reshape(-1, 3)
    return set(np.unique(q[:, 0] << 16 | q[:, 1] << 8 | q[:, 2]).tolist())


def _has_color(colors, hex_color):
    # exact line colour: lines are 1.4 px wide, so their inner pixels carry the colour unblended
    return int(hex_color[1:], 16) in colors


def test_each_actuator_has_its_colour_in_every_actuator_plot(written):
    import matplotlib.image as mpimg

    for name in ("ik.png", "forces.png", "deflection.png", "tau.png", "condition.png"):
        colors = _colors(mpimg.imread(os.path.join(written, name)))
        for i in range(6):
            assert _has_color(colors, actuator_color(i)), (name, i)


def test_report_html_loads_nothing_from_outside(written):
    html = open(os.path.join(written, "report.html"), encoding="utf-8").read()
    assert len(html) < 3_000_000
    assert not re.search(r"<script[^>]+src=", html, re.I)
    assert not re.search(r"<link[^>]+stylesheet", html, re.I)
    assert not re.search(r"@import|url\(", html, re.I)
    # no address of any kind: every http(s) or protocol-relative reference is a request in waiting
    assert not re.search(r"https?:|[\"'(]//[a-z]", html, re.I)
    assert "__STYLE__" not in html and "__SCRIPT__" not in html and "__DATA__" not in html


def test_report_html_embeds_frames_matching_the_results(written, solved):
    _, model, r, _ = solved
    html = open(os.path.join(written, "report.html"), encoding="utf-8").read()
    m = re.search(r'<script id="report-data" type="application/json">(.*?)</script>', html, re.S)
    data = json.loads(m.group(1))
    anim = data["anim"]
    t = np.array(anim["t"])
    assert t[0] == r.t[0] and abs(t[-1] - r.t[-1]) < 1e-9 and np.all(np.diff(t) > 0)
    # frame forces are the actuator forces at those times (4 significant digits kept: 5e-4)
    idx = np.searchsorted(r.t, t - 1e-9)
    assert np.allclose(np.array(anim["force"]), r.u[idx], rtol=6e-4, atol=1e-9)
    assert data["names"] == model.limb_names
    assert data["model_summary"] == model.summary()


def test_read_results_names_a_missing_column(tmp_path, solved):
    folder, model, _, _ = solved
    lines = open(os.path.join(folder, "results.csv")).read().splitlines()
    cols = lines[0].split(",")
    k = cols.index("tau_3")
    bad = [",".join(c for j, c in enumerate(line.split(",")) if j != k) for line in lines]
    path = tmp_path / "results.csv"
    path.write_text("\n".join(bad) + "\n")
    with pytest.raises(ValueError, match="tau_3"):
        read_results(str(path), model)


# ----------------------------------------------------------------------------------------------
# every example model (issue 9): the report's geometry, plots and data for any PKM

EXAMPLES = [("planar_3rrr", "planar_3rrr_circle"), ("five_bar", "five_bar_circle"), ("delta_3ruu", "delta_pick"),
            ("planar_4rrr_redundant", "planar_4rrr_circle"), ("recupera_torso", "torso_sinusoid")]
EXAMPLE_IDS = [m for m, _ in EXAMPLES]


def example_paths(name, traj):
    from pkm_references import ROOT

    return (os.path.join(ROOT, "examples", "models", f"{name}.yaml"),
            os.path.join(ROOT, "examples", "trajectories", f"{traj}.yaml"))


def short_trajectory(traj_path, folder, rate=200, duration=1.5):
    """The example trajectory at a lower rate (and a sinusoid cut to `duration`): the same motion
    for the tests at a fraction of the samples. Returns the written file's path."""
    import yaml

    with open(traj_path) as f:
        d = yaml.safe_load(f)
    d["rate"] = min(d.get("rate", rate), rate)
    if d["kind"] == "sinusoid":
        d["duration"] = min(d["duration"], duration)
    path = os.path.join(str(folder), os.path.basename(traj_path))
    with open(path, "w") as f:
        yaml.safe_dump(d, f, sort_keys=False)
    return path


def mixed_planar_spec():
    """A planar [x, y, c] model with what no example has: a limb of two actuated prismatic joints
    (the first without a point) and a revolute, a revolute-actuated RRR limb and a passive RRR
    limb (the 3-RRR's limbs 2 and 3): mixed actuator kinds, several actuators on one limb, a
    passive limb."""
    import yaml
    from pkm_references import ROOT

    with open(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")) as f:
        spec = yaml.safe_load(f)
    inertia = [[1e-4, 0, 0], [0, 1e-4, 0], [0, 0, 1e-4]]
    slider = {"name": "slider", "attach": [0.0, 0.0, 0.0], "joints": [
        {"type": "prismatic", "axis": [1, 0, 0], "actuated": True, "limits": [-0.2, 0.2]},
        {"type": "prismatic", "axis": [0, 1, 0], "actuated": True, "limits": [-0.2, 0.2], "point": [0.0, -0.2, 0.0]},
        {"type": "revolute", "axis": [0, 0, 1], "point": [0.0, 0.0, 0.0]}],
        "bodies": [{"mass": 0.3, "com": [0, -0.2, 0], "inertia": inertia},
                   {"mass": 0.1, "com": [0, -0.1, 0], "inertia": inertia}, {"mass": 0}]}
    spec["limbs"] = [slider, spec["limbs"][1], spec["limbs"][2]]
    for j in spec["limbs"][2]["joints"]:
        j.pop("actuated", None)
    spec["name"] = "mixed-planar"
    spec["actuators"] = {"stiffness": [5000, 5000, 200], "motor_inertia": [2, 2, 0.02], "motor_damping": [1, 1, 0.05]}
    return spec


@pytest.fixture(scope="module", params=EXAMPLES + [("mixed", None)], ids=EXAMPLE_IDS + ["mixed"])
def any_model(request, tmp_path_factory):
    """(model, results, table) of every example (and the mixed model) along a shortened motion."""
    folder = tmp_path_factory.mktemp(request.param[0])
    if request.param[0] == "mixed":
        model = seapkm.model_from_dict(mixed_planar_spec())
        traj = seapkm.load_trajectory(short_trajectory(example_paths("planar_3rrr", "planar_3rrr_circle")[1], folder))
    else:
        mpath, tpath = example_paths(*request.param)
        model = seapkm.load_model(mpath)
        traj = seapkm.load_trajectory(short_trajectory(tpath, folder))
    results = seapkm.solve(model, traj)
    results.to_csv(str(folder / "results.csv"))
    return model, results, read_results(str(folder / "results.csv"), model), folder


def test_any_model_reads_back_with_its_task_coordinates_and_actuators(any_model):
    model, r, table, _ = any_model
    assert table.task_names == model.task and table.task.shape == (len(r.t), model.task_dof)
    assert np.array_equal(table.task, r.x[:, 0, :])
    assert table.n_actuators == model.n_actuators and table.n_limbs == model.n_limbs
    assert np.array_equal(table.u, r.u) and np.array_equal(table.limb_condition, r.limb_condition)
    assert table.names == model.actuator_names and table.actuated_types == model.actuated_types


def test_drawn_limbs_close_at_the_platform_and_stand_on_the_base(any_model):
    # the chain of joint points is rebuilt from the task coordinates of the file (limb IK and the
    # product of exponentials): its last point is the limb's platform point carried by the
    # platform pose of the solver (1e-9 m: Newton tolerance 1e-12), its first point does not move
    model, r, table, _ = any_model
    idx = np.arange(0, len(r.t), 7)
    geo = animation_geometry(model, table.task[idx])
    T = r.platform_pose[idx]
    for l, chain in enumerate(geo["chains"]):
        limb = model.spec["limbs"][l]
        end = np.asarray(limb.get("attach", model.platform_points()[l]), float)
        want = np.einsum("nij,j->ni", T[:, :3, :3], end) + T[:, :3, 3]
        assert np.abs(chain["points"][:, -1] - want).max() < 1e-9, l
        assert np.abs(chain["points"][:, 0] - chain["points"][0, 0]).max() == 0.0, l
        # one drawn joint per model joint, the actuated ones naming their actuator
        acts = [j["actuator"] for j in chain["joints"] if j["actuator"] >= 0]
        assert acts == [i for i, (m, _) in enumerate(model.actuators) if m == l]
        assert len(chain["joints"]) == model.limb_joint_counts[l]


def test_drawn_joint_points_follow_the_solver_joint_values(any_model):
    # the report's own inverse kinematics gives the solver's joint values (same IK, no derivatives)
    from seapkm.report import limb_joint_values

    model, r, table, _ = any_model
    q = limb_joint_values(model, table.task)
    assert np.abs(q - r.q).max() < 1e-9


def test_any_model_writes_non_blank_plots_and_a_report(any_model):
    import matplotlib.image as mpimg

    model, r, table, folder = any_model
    # the PNGs of every example are written by test_cli's end-to-end test; here those of the model
    # with both actuator kinds (one axis per kind) and a passive limb
    png = model.name == "mixed-planar"
    paths = write_report(str(folder), table, model, png=png)
    for name in PLOT_FILES if png else ():
        img = mpimg.imread(os.path.join(str(folder), name))
        assert img[..., :3].std() > 0.05, name
        if name in ("ik.png", "forces.png"):
            assert img.shape[0] > 900, name  # two axes groups: prismatic and revolute
    html = open(paths[-1], encoding="utf-8").read()
    data = json.loads(re.search(r'<script id="report-data" type="application/json">(.*?)</script>', html,
                                re.S).group(1))
    anim = data["anim"]
    assert len(anim["chains"]) == model.n_limbs == len(data["limbs"])
    assert len(anim["force"][0]) == model.n_actuators == len(data["names"])
    assert anim["view"] == ("top" if model.is_planar else "3d")
    assert data["meta"]["task"] == model.task
    # units per actuator kind, SI
    units = {"prismatic": "N", "revolute": "N m"}
    for i, kind in enumerate(model.actuated_types):
        assert anim["force_units"][anim["force_kind"][i]] == units[kind]
    u_plots = [p for p in data["plots"] if p["id"] in ("u", "u_prismatic", "u_revolute")]
    assert sorted(p["unit"] for p in u_plots) == sorted({units[k] for k in model.actuated_types})
    # the task plots show the model's coordinates only
    shown = [s["name"] for p in data["plots"] if p["id"].startswith("task_") for s in p["series"]]
    assert shown == model.task


def test_read_results_skips_comment_lines(tmp_path, solved):
    # a comment line before or after the header (e.g. naming the actuators by limb) is not data
    folder, model, r, _ = solved
    lines = open(os.path.join(folder, "results.csv")).read().splitlines()
    path = tmp_path / "results.csv"
    path.write_text("\n".join(["# actuators: " + " ".join(model.actuator_names), lines[0], "# units: SI"]
                              + lines[1:]) + "\n")
    table = read_results(str(path), model)
    assert np.array_equal(table.u, r.u)


# ----------------------------------------------------------------------------------------------
# the demo's controller comparison (issue 10.4): decay rate, late error, peak motor forces

COMPARISON_SECONDS = 1.2


def planar_comparison_report(folder):
    """The planar 3-RRR's controller comparison (seapkm.demo.comparison_runs, COMPARISON_SECONDS of
    the figure-eight) in a report of a short solve of the same model. Returns (model, runs,
    report.html path)."""
    from seapkm.demo import POLE, comparison_runs
    from seapkm.report import tracking_card

    model_path, traj_path = example_paths("planar_3rrr", "planar_3rrr_figure8")
    model = seapkm.load_model(model_path)
    runs, styles = comparison_runs(model, seapkm.load_trajectory(traj_path), COMPARISON_SECONDS)
    card = tracking_card(runs, "Controllers: tracking error", "made by the test", model=model, styles=styles,
                         designed_rate=POLE)
    short = seapkm.load_trajectory(short_trajectory(traj_path, folder, rate=100, duration=1.0))
    seapkm.solve(model, short).to_csv(os.path.join(str(folder), "results.csv"))
    table = read_results(os.path.join(str(folder), "results.csv"), model)
    write_report(str(folder), table, model, png=False, cards=[card])
    return model, runs, os.path.join(str(folder), "report.html")


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    return planar_comparison_report(tmp_path_factory.mktemp("comparison"))


def _embedded(path):
    text = open(path, encoding="utf-8").read()
    m = re.search(r'<script id="report-data" type="application/json">(.*?)</script>', text, re.S)
    return json.loads(m.group(1).replace("<\\/", "</"))


def test_designed_response_solves_the_closed_loop_equation():
    # against scipy's adaptive integrator (an independent route): (d/ds + 1)^5 w = 0 with w the
    # integral of the error, w(0) = 0, w'(0) = 1; and (d/ds + 1)^4 e = 0 from e(0) = 1
    from math import comb

    from scipy.integrate import solve_ivp

    from seapkm.report import designed_response

    for order, integral in ((5, True), (4, False)):
        s, e = designed_response(order, integral, s_max=20.0, n=2001)
        A = np.zeros((order, order))
        A[:-1, 1:] = np.eye(order - 1)
        A[-1] = [-comb(order, j) for j in range(order)]
        x0 = np.zeros(order)
        x0[1 if integral else 0] = 1.0
        sol = solve_ivp(lambda _, x: A @ x, (0, 20), x0, t_eval=s, rtol=1e-12, atol=1e-15, method="DOP853")
        ref = np.abs(sol.y[1 if integral else 0])
        assert np.max(np.abs(e - ref)) < 1e-9, (order, integral)
    # without integral action the response is e^-s sum_{k<4} s^k / k!
    s, e = designed_response(4, False, s_max=20.0, n=2001)
    assert np.allclose(e, np.exp(-s) * (1 + s + s**2 / 2 + s**3 / 6), atol=1e-12)


def test_decay_rate_recovers_the_pole_of_a_designed_response():
    # a made-up error: the designed response at sigma from 3 mm down to a floor of 1e-7 m (the
    # window stops at twice it), sampled at 200 Hz
    from seapkm.report import decay_rate, designed_response

    s, h = designed_response()
    t = np.arange(0, 3.0, 0.005)
    for sigma in (8.0, 17.0, 45.0):
        err = np.maximum(3e-3 * np.interp(sigma * t, s, h, right=0.0), 1e-7)
        d = decay_rate(t, err)
        assert abs(d["rate"] - sigma) < 1e-2 * sigma, (sigma, d)
        assert d["samples"] >= 5 and d["fall"] > 5
    # an error that grows, and one whose late level is close to its start: no rate, with the reason
    grows = decay_rate(t, 1e-3 * np.exp(t))
    assert np.isnan(grows["rate"]) and grows["reason"] == "the error does not fall"
    flat = decay_rate(t, 2e-3 * (0.3 + 0.7 * np.exp(-20 * t)))
    assert np.isnan(flat["rate"]) and "late error 30 % of the start" in flat["reason"]


def test_flatness_on_the_exact_planar_model_decays_at_the_designed_rate(comparison):
    # issue 10.1: from an initial offset on the exact model the error decays with the placed poles;
    # measured 30.03 1/s for lambda = 30 1/s (RK4 at 1 kHz, 200 Hz output). Margin: 5 %.
    from seapkm.demo import POLE
    from seapkm.report import decay_rate

    _, runs, _ = comparison
    sim = runs["flatness (exact model, offset)"]
    rate = decay_rate(sim.t, sim.pos_err)["rate"]
    assert abs(rate - POLE) < 0.05 * POLE, rate


def test_comparison_table_in_the_report_holds_the_figures_of_the_runs(comparison):
    # every number of the table, read back from report.html, against the run's own arrays
    from seapkm.demo import MOTOR_NOISE, NOISE
    from seapkm.report import decay_rate

    model, runs, path = comparison
    card = _embedded(path)["cards"][0]
    table = card["table"]
    assert len(table["rows"]) == len(runs) == 8
    labels = list(runs)
    assert sum("noise" in label for label in labels) == 2 and NOISE > 0 and MOTOR_NOISE > 0
    head = table["columns"]
    assert head[:3] == ["peak error (m)", "late error (m)", "late angle error (rad)"]
    assert head[3] == "decay rate σ (1/s)" and head[4] == "peak |τ| (N m)"  # revolute actuators: N m

    def close(a, b):
        return abs(a - b) <= 5e-4 * abs(b) + 1e-300

    for row, label in zip(table["rows"], labels):
        sim = runs[label]
        assert f"{row['name']} ({row['joint']})" == label
        late = sim.t >= sim.t[0] + 0.5 * (sim.t[-1] - sim.t[0])  # the last half of the run's time
        cells = [c[0] for c in row["cells"]]
        assert close(cells[0], sim.pos_err.max()), label
        if "lost_at" in sim.info:
            assert cells[1] == cells[2] == f"lost at {sim.info['lost_at']:.3g} s", label
            assert sim.t[-1] < COMPARISON_SECONDS  # the run ends where tracking was lost
        else:
            assert close(cells[1], sim.pos_err[late].max()) and close(cells[2], sim.rot_err[late].max()), label
        rate = decay_rate(sim.t, sim.pos_err)["rate"]
        assert (cells[3] == "—") if np.isnan(rate) else close(cells[3], rate), label
        assert close(cells[4], np.abs(sim.tau).max()), label
    # the interactive plots draw the same runs: each series' samples are the run's errors
    pos = next(p for p in card["plots"] if p["id"] == "track_pos")
    for s in pos["series"]:
        sim = runs[s["name"]]
        idx = np.abs(sim.t[None, :] - np.asarray(s["t"])[:, None]).argmin(axis=1)  # t rounded to 6 digits
        assert np.allclose(s["y"], sim.pos_err[idx], rtol=1e-3, atol=0), s["name"]
        assert s["t"][-1] == pytest.approx(sim.t[-1])


def test_comparison_ranks_the_laws_as_the_planar_control_tests_say(comparison):
    # the ordering of tests/python/test_planar_control.py, on the report's runs: flatness settles
    # below PD at the same bandwidth; the rigid feed-forward under the errors is lost; the SEA
    # feed-forward on the exact model holds the track; sensor noise raises the flatness law's late
    # error (it differentiates the measurements: 1.6e-4 -> 6.6e-4 m over 3 s)
    _, runs, _ = comparison
    late = {k: s.pos_err[s.t >= s.t[-1] / 2].max() for k, s in runs.items()}
    assert late["flatness (5 % mass error, offset)"] < late["pd (5 % mass error, offset)"]
    assert "lost_at" in runs["rigid-feedforward (5 % mass error, offset)"].info
    assert runs["sea-feedforward (exact model)"].pos_err.max() < 1e-6
    assert late["flatness (5 % mass error, offset, noise)"] > 2 * late["flatness (5 % mass error, offset)"]


def test_simulation_report_shows_the_motor_force_limit_and_its_saturation(tmp_path):
    # a planar 3-RRR with actuators.force_limit under flatness through force-limited motors (the
    # same limit, seapkm.hardware): the report of its tracking.csv draws the limit on the motor
    # force plot and counts the output samples at it, as the file's tau columns say
    import yaml

    from seapkm.controllers import Reference, make_controller
    from seapkm.hardware import HardwareController
    from seapkm.report import read_tracking, write_simulation_report
    from seapkm.simulate import simulate

    model_path, traj_path = example_paths("planar_3rrr", "planar_3rrr_figure8")
    with open(model_path) as f:
        spec = yaml.safe_load(f)
    spec["actuators"]["force_limit"] = 0.8  # N m; the figure-eight needs about 1 N m
    model = seapkm.model_from_dict(spec)
    traj = seapkm.load_trajectory(traj_path)
    hw = HardwareController(make_controller("flatness", Reference(model, traj)), force_limit=0.8)
    sim = simulate(model, traj, hw, hold=True, duration=1.0, rate=100, stop_error=None)
    assert hw.saturated  # the limit is hit
    sim.to_csv(str(tmp_path / "tracking.csv"))
    write_simulation_report(str(tmp_path), read_tracking(str(tmp_path / "tracking.csv"), model), model)
    data = _embedded(str(tmp_path / "report.html"))
    cols = np.genfromtxt(tmp_path / "tracking.csv", delimiter=",", names=True)
    tau = np.column_stack([cols[f"tau_{i}"] for i in (1, 2, 3)])
    expected = int(np.sum(np.any(np.abs(tau) >= 0.8 * (1 - 1e-9), axis=1)))
    assert 0 < expected < len(tau)
    tile = next(r for r in data["summary"] if r["label"] == "output samples at the motor force limit")
    assert tile["value"] == expected and f"of {len(tau)}" in tile["unit"]
    first = cols["t"][np.argmax(np.any(np.abs(tau) >= 0.8 * (1 - 1e-9), axis=1))]
    assert f"first at t = {first:.4g} s" in tile["unit"]
    plot = next(p for p in data["plots"] if p["id"] == "tau")
    limits = [s for s in plot["series"] if s["name"] == "limit ±0.8"]
    assert len(limits) == 2 and {limits[0]["y"][0], limits[1]["y"][0]} == {0.8, -0.8}
