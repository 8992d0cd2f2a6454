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
