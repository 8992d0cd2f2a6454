"""The report: results.csv read back, the animation geometry, the PNG plots and report.html's
self-containment (the browser test is test_report_browser.py). Runtime about 6 s (the plots)."""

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
