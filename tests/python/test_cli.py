"""The `seapkm` command line on good and bad input: exit codes (0 ok, 1 computation failed, 2 bad
input, 3 output not writable), one-line errors without a traceback, help by example, `report`
and `demo` end to end. Runtime about 20 s (the demo and one report make plots)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

import seapkm
from pkm_references import ROOT, TORSO_MODEL, solve_peak_rss_mb
from seapkm.cli import EXIT_FAILED, EXIT_INPUT, EXIT_OK, EXIT_OUTPUT, main
from seapkm.plots import PLOT_FILES

SHORT_TRAJ = {"seapkm": 1, "kind": "sinusoid", "duration": 1.0, "rate": 100,
              "amplitude": [0.005, 0, 0.005, 0.05, 0.05, 0.05], "omega": [2, 2, 2, 2, 2, 2]}


def _write(path, data):
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return str(path)


def _torso_spec():
    with open(TORSO_MODEL) as f:
        return yaml.safe_load(f)


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(err, command):
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"seapkm {command}: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_help_teaches_by_example(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0
    assert "examples:" in out
    for cmd in ("seapkm demo", "seapkm check", "seapkm solve", "seapkm report"):
        assert cmd in out, cmd
    for sub in ("solve", "check", "report", "demo"):
        with pytest.raises(SystemExit):
            main([sub, "--help"])
        assert "example: seapkm " + sub in capsys.readouterr().out, sub


def test_no_command_prints_help_and_exits_2(capsys):
    code, out, _ = _run(capsys)
    assert code == EXIT_INPUT and "examples:" in out


def test_solve_good_input_writes_results(tmp_path, capsys):
    traj = _write(tmp_path / "traj.yaml", SHORT_TRAJ)
    code, out, err = _run(capsys, "solve", TORSO_MODEL, traj, "--out", tmp_path / "out")
    assert code == EXIT_OK, err
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:7] == ["t", "x", "y", "z", "a", "b", "c"] and "cond_A" in header
    assert "peak |u|" in out and "computation time per sample" in out


def test_malformed_yaml_exits_2_naming_the_file(tmp_path, capsys):
    bad = _write(tmp_path / "bad.yaml", "seapkm: 1\nlimbs: [\n  - {name: a\n")
    code, _, err = _run(capsys, "check", bad)
    assert code == EXIT_INPUT
    assert err.startswith("seapkm check: error: ") and "bad.yaml" in err and "malformed YAML" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("which", ["model", "trajectory"])
def test_malformed_yaml_is_one_line(tmp_path, capsys, which):
    bad = _write(tmp_path / "bad.yaml", "seapkm: 1\nlimbs: [\n  - {name: a\n")
    argv = ("check", bad) if which == "model" else ("check", TORSO_MODEL, bad)
    code, _, err = _run(capsys, *argv)
    assert code == EXIT_INPUT
    line = _one_line_error(err, "check")
    assert "bad.yaml" in line and "line 3" in line


def test_unknown_field_is_named(tmp_path, capsys):
    spec = _torso_spec()
    spec["limbs"][2]["joints"][1]["axys"] = [1, 0, 0]
    code, _, err = _run(capsys, "check", _write(tmp_path / "m.yaml", spec))
    assert code == EXIT_INPUT
    line = _one_line_error(err, "check")
    assert "limbs[2].joints[1].axys" in line and "unknown field" in line


def test_unknown_trajectory_field_is_named(tmp_path, capsys):
    traj = dict(SHORT_TRAJ, amplitudes=[0] * 6)
    code, _, err = _run(capsys, "solve", TORSO_MODEL, _write(tmp_path / "t.yaml", traj), "--out", tmp_path)
    assert code == EXIT_INPUT
    assert "amplitudes" in _one_line_error(err, "solve")


@pytest.mark.parametrize("where", ["stiffness", "amplitude", "waypoint"])
def test_wrong_lengths_are_named(tmp_path, capsys, where):
    spec, traj = _torso_spec(), dict(SHORT_TRAJ)
    if where == "stiffness":
        spec["actuators"]["stiffness"] = spec["actuators"]["stiffness"][:5]
        expect = "actuators.stiffness"
    elif where == "amplitude":
        traj["amplitude"] = [0.01] * 5
        expect = "amplitude"
    else:
        traj = {"seapkm": 1, "kind": "point-to-point", "rate": 100, "durations": [1.0],
                "waypoints": [[0] * 6, [0] * 7]}
        expect = "waypoints[1]"
    code, _, err = _run(capsys, "solve", _write(tmp_path / "m.yaml", spec), _write(tmp_path / "t.yaml", traj),
                        "--out", tmp_path / "out")
    assert code == EXIT_INPUT
    line = _one_line_error(err, "solve")
    assert expect in line and re.search(r"\b(5|7)\b", line), line


def test_unreachable_pose_mid_trajectory_names_the_first_failing_sample(tmp_path, capsys):
    # z rises 0.2 m: beyond the legs' +-45 mm stroke somewhere inside the first segment
    traj = {"seapkm": 1, "kind": "point-to-point", "rate": 100, "durations": [1.0, 1.0],
            "waypoints": [[0] * 6, [0, 0, 0.2, 0, 0, 0], [0] * 6]}
    path = _write(tmp_path / "t.yaml", traj)
    code, _, err = _run(capsys, "solve", TORSO_MODEL, path, "--out", tmp_path / "out")
    assert code == EXIT_FAILED
    line = _one_line_error(err, "solve")
    m = re.search(r"sample (\d+) \(t = ([0-9.eE+-]+) s\)", line)
    assert m, line
    i, t = int(m.group(1)), float(m.group(2))
    assert 0 < t < 2.0 and abs(t - i / 100) < 1e-9
    # independent check without limits: the named sample is the first one outside the stroke
    model = seapkm.load_model(TORSO_MODEL)
    free = seapkm.solve(model, seapkm.load_trajectory(path), seapkm.SolverOptions(check_joint_limits=False))
    outside = np.any(np.abs(free.theta) > 0.045, axis=1)
    assert outside[i] and not outside[:i].any()
    assert not (tmp_path / "out" / "results.csv").exists()


def test_check_reports_the_failing_trajectory(tmp_path, capsys):
    traj = {"seapkm": 1, "kind": "point-to-point", "rate": 100, "durations": [1.0],
            "waypoints": [[0] * 6, [0, 0, 0, 0, 0.6, 0]]}
    code, out, err = _run(capsys, "check", TORSO_MODEL, _write(tmp_path / "t.yaml", traj))
    assert code == EXIT_FAILED
    assert "trajectory NOT OK" in out and "t = " in out and "Traceback" not in out + err


def test_results_folder_not_writable_exits_3(tmp_path, capsys):
    # tests run as root, where chmod does not stop writes: a folder below a regular file cannot exist
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    code, _, err = _run(capsys, "solve", TORSO_MODEL, traj, "--out", blocker / "sub")
    assert code == EXIT_OUTPUT
    assert "file.txt" in _one_line_error(err, "solve")
    code, _, err = _run(capsys, "demo", "--out", blocker / "demo")
    assert code == EXIT_OUTPUT
    _one_line_error(err, "demo")


def test_report_that_cannot_be_written_exits_3(tmp_path, capsys):
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    out = tmp_path / "out"
    assert _run(capsys, "solve", TORSO_MODEL, traj, "--out", out)[0] == EXIT_OK
    (out / "report.html").mkdir()  # a folder where the file should go: the final rename fails
    code, _, err = _run(capsys, "report", out, "--model", TORSO_MODEL)
    assert code == EXIT_OUTPUT
    assert "cannot write" in _one_line_error(err, "report")
    assert not [p for p in os.listdir(out) if p.startswith(".tmp")]


def test_missing_model_file_is_bad_input(tmp_path, capsys):
    code, _, err = _run(capsys, "check", tmp_path / "nope.yaml")
    assert code == EXIT_INPUT
    assert "nope.yaml" in _one_line_error(err, "check")


def test_report_without_results_is_one_line(tmp_path, capsys):
    code, _, err = _run(capsys, "report", tmp_path)
    assert code == EXIT_INPUT
    assert "results.csv" in _one_line_error(err, "report")
    code, _, err = _run(capsys, "report", tmp_path / "missing")
    assert code == EXIT_INPUT
    _one_line_error(err, "report")


def test_solve_keeps_the_model_so_report_needs_no_model_flag(tmp_path, capsys):
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    assert _run(capsys, "solve", TORSO_MODEL, traj, "--out", tmp_path / "out")[0] == EXIT_OK
    assert (tmp_path / "out" / "model.yaml").is_file()
    assert _run(capsys, "report", tmp_path / "out")[0] == EXIT_OK
    assert (tmp_path / "out" / "report.html").stat().st_size > 0


def test_report_needs_the_model_when_the_folder_has_none(tmp_path, capsys):
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    assert _run(capsys, "solve", TORSO_MODEL, traj, "--out", tmp_path / "out")[0] == EXIT_OK
    (tmp_path / "out" / "model.yaml").unlink()
    code, _, err = _run(capsys, "report", tmp_path / "out")
    assert code == EXIT_INPUT
    assert "--model" in _one_line_error(err, "report")


def test_report_rejects_results_of_another_model(tmp_path, capsys):
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    assert _run(capsys, "solve", TORSO_MODEL, traj, "--out", tmp_path / "out")[0] == EXIT_OK
    csv = tmp_path / "out" / "results.csv"
    lines = csv.read_text().splitlines()
    cols = lines[0].split(",")
    keep = [k for k, c in enumerate(cols) if not c.endswith("_6")]
    csv.write_text("\n".join(",".join(line.split(",")[k] for k in keep) for line in lines) + "\n")
    code, _, err = _run(capsys, "report", tmp_path / "out", "--model", TORSO_MODEL)
    assert code == EXIT_INPUT
    assert "5 actuators" in _one_line_error(err, "report")


def test_report_from_a_solve_folder_writes_plots_and_html(tmp_path, capsys):
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    out = tmp_path / "out"
    assert _run(capsys, "solve", TORSO_MODEL, traj, "--out", out)[0] == EXIT_OK
    code, stdout, err = _run(capsys, "report", out, "--model", TORSO_MODEL)
    assert code == EXIT_OK, err
    for name in PLOT_FILES + ("report.html",):
        assert (out / name).stat().st_size > 10_000, name
        assert str(out / name) in stdout
    # nothing half-written left behind (atomic writes go through hidden temporary files)
    assert not [p for p in os.listdir(out) if p.startswith(".tmp")]


def test_demo_writes_the_whole_folder_and_prints_it_last(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "demo"
    code, stdout, err = _run(capsys, "demo", "--out", out)
    assert code == EXIT_OK, err
    for name in ("results.csv", "model.yaml", "report.html") + PLOT_FILES:
        assert (out / name).stat().st_size > 5_000, name
    assert seapkm.load_model(str(out / "model.yaml")).summary() == seapkm.load_model(TORSO_MODEL).summary()
    tail = [line for line in stdout.splitlines() if line.strip()][-2:]
    assert any(str(out) in line for line in tail)
    for label in ("peak |u|", "peak |du|", "peak |d2u|", "peak |tau|", "peak spring deflection",
                  "worst limb condition number", "worst actuation condition number", "computation time per sample"):
        assert label in stdout, label
    # the shipped trajectory: 13.4 s at 500 Hz
    assert len((out / "results.csv").read_text().splitlines()) == 1 + 6701
    # the controller comparison (issue 5): its plot, embedded in the report
    assert (out / "tracking.png").stat().st_size > 5_000
    assert "Controllers: tracking error" in (out / "report.html").read_text()
    assert "sea-feedforward (exact model)" in stdout


def test_demo_outside_the_repository_says_where_to_run_it(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("seapkm.demo.find_examples", lambda: None)
    code, _, err = _run(capsys, "demo", "--out", tmp_path / "demo")
    assert code == EXIT_INPUT
    assert "examples" in _one_line_error(err, "demo")


def test_installed_command_reports_bad_input_without_traceback(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    if not os.path.exists(exe):
        pytest.skip(f"no seapkm command next to {sys.executable}")
    spec = _torso_spec()
    spec["platform"]["colour"] = "red"
    bad = _write(tmp_path / "bad.yaml", spec)
    p = subprocess.run([exe, "check", bad], capture_output=True, text=True, timeout=60)
    assert p.returncode == EXIT_INPUT
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    p = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "examples:" in p.stdout


# ----------------------------------------------------------------------------------------------
# every example model through check, solve, report and export-mjcf (issue 9)

from test_report import EXAMPLE_IDS, EXAMPLES, example_paths, mixed_planar_spec, short_trajectory  # noqa: E402


@pytest.mark.parametrize("name,traj", EXAMPLES, ids=EXAMPLE_IDS)
def test_every_example_checks_solves_reports_and_exports(tmp_path, capsys, name, traj):
    model_path, traj_path = example_paths(name, traj)
    traj_path = short_trajectory(traj_path, tmp_path)
    model = seapkm.load_model(model_path)

    code, out, err = _run(capsys, "check", model_path, traj_path)
    assert code == EXIT_OK, err
    assert model.summary() in out and "trajectory OK" in out
    for label in model.actuator_names:
        line = rf"^  {re.escape(label)}\s*: actuated coordinate in \[.*\] (m|rad), limit margin"
        assert re.search(line, out, re.M), label

    out_dir = tmp_path / "out"
    code, out, err = _run(capsys, "solve", model_path, traj_path, "--out", out_dir)
    assert code == EXIT_OK, err
    header = (out_dir / "results.csv").read_text().splitlines()[0].split(",")
    groups = [f"{k}_{i}" for i in range(1, model.n_actuators + 1)
              for k in ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau")]
    assert header == ["t", *model.task, *groups, *[f"cond_J_{l}" for l in range(1, model.n_limbs + 1)], "cond_A"]
    unit = "N" if set(model.actuated_types) == {"prismatic"} else "N m"
    assert re.search(rf"peak \|u\|\s+\S+ {unit}$", out, re.M), out
    # the folder carries the model: `seapkm report DIR` needs nothing else
    assert seapkm.load_model(str(out_dir / "model.yaml")).summary() == model.summary()

    code, out, err = _run(capsys, "report", out_dir)
    assert code == EXIT_OK, err
    for f in PLOT_FILES + ("report.html",):
        assert (out_dir / f).stat().st_size > 10_000, f
    assert f'"view":"{"top" if model.is_planar else "3d"}"' in (out_dir / "report.html").read_text()

    import xml.etree.ElementTree as ET

    for sea in ([], ["--sea"]):
        xml = tmp_path / f"model{'_sea' if sea else ''}.xml"
        code, out, err = _run(capsys, "export-mjcf", model_path, *sea, "--out", xml)
        assert code == EXIT_OK, err
        root = ET.parse(xml).getroot()
        assert root.tag == "mujoco" and root.find("worldbody") is not None
        assert len(root.findall("./actuator/*")) == model.n_actuators, xml  # a motor per actuated joint


def test_check_and_solve_name_each_actuator_of_a_mixed_model(tmp_path, capsys):
    # two prismatic actuators on one limb, a revolute one on another, a passive limb: one line per
    # actuator in its unit, the limbs without exactly one actuator on their own line, peaks per kind
    model_path = _write(tmp_path / "mixed.yaml", mixed_planar_spec())
    traj = short_trajectory(example_paths("planar_3rrr", "planar_3rrr_circle")[1], tmp_path)
    code, out, err = _run(capsys, "check", model_path, traj)
    assert code == EXIT_OK, err
    assert re.search(r"^  slider\.j0\s*: actuated coordinate in \[.*\] m, limit margin [0-9.e-]+ m$", out, re.M), out
    assert re.search(r"^  limb2\s*: actuated coordinate in \[.*\] rad, limit margin [0-9.e-]+ rad, worst condition",
                     out, re.M), out
    assert re.search(r"^  slider\s*: 2 actuators, worst condition number", out, re.M)
    assert re.search(r"^  limb3\s*: passive limb, worst condition number", out, re.M)
    code, out, err = _run(capsys, "solve", model_path, traj, "--out", tmp_path / "out")
    assert code == EXIT_OK, err
    assert re.search(r"peak \|u\| \(prismatic actuators\)\s+\S+ N$", out, re.M)
    assert re.search(r"peak \|u\| \(revolute actuators\)\s+\S+ N m$", out, re.M)
    assert re.search(r"peak spring deflection \|q_m - theta\| \(revolute actuators\)\s+\S+ rad$", out, re.M)
    assert _run(capsys, "report", tmp_path / "out")[0] == EXIT_OK


def test_solve_into_a_closed_pipe_exits_quietly(tmp_path):
    # `seapkm solve ... | head -1`: the reader is gone before the summary is printed
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    if not os.path.exists(exe):
        pytest.skip(f"no seapkm command next to {sys.executable}")
    traj = _write(tmp_path / "t.yaml", SHORT_TRAJ)
    p = subprocess.Popen([exe, "solve", TORSO_MODEL, traj, "--out", str(tmp_path / "out")], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=60) == 141, err
    assert err == ""
    assert (tmp_path / "out" / "results.csv").is_file()


def test_report_of_a_simulation_folder(tmp_path, capsys):
    # `seapkm simulate` keeps the model beside tracking.csv; `seapkm report DIR` then draws the
    # simulated mechanism with its tracking errors, spring and motor forces (issue 14)
    import json

    model_path, traj_path = example_paths("planar_3rrr", "planar_3rrr_circle")
    out = tmp_path / "sim"
    code, _, err = _run(capsys, "simulate", model_path, traj_path, "--duration", "0.3", "--rate", "100",
                        "--controller", "flatness", "--offset", "0.002", "0", "0.01", "--out", out)
    assert code == EXIT_OK, err
    assert (out / "model.yaml").is_file() and not (out / "results.csv").exists()
    code, stdout, err = _run(capsys, "report", out)
    assert code == EXIT_OK, err
    html = (out / "report.html").read_text()
    data = json.loads(re.search(r'<script id="report-data" type="application/json">(.*?)</script>', html,
                                re.S).group(1))
    ids = [p["id"] for p in data["plots"]]
    assert {"pos_err", "rot_err", "task_x", "task_c", "u", "tau", "qm"} <= set(ids), ids
    tracking = np.loadtxt(out / "tracking.csv", delimiter=",", skiprows=1)
    assert data["summary"][0]["label"] == "max position error"
    assert abs(data["summary"][0]["value"] - tracking[:, 1].max()) <= 1e-4 * tracking[:, 1].max()
    assert len(data["anim"]["chains"]) == 3 and data["anim"]["view"] == "top"
    # an offset of the wrong length names the model's task coordinates
    code, _, err = _run(capsys, "simulate", model_path, traj_path, "--offset", "0", "0", "--out", out)
    assert code == EXIT_INPUT and "[x, y, c]" in _one_line_error(err, "simulate")


def test_quiet_and_json_summaries(tmp_path, capsys):
    # --quiet prints nothing on success; --json one JSON document with the same numbers as the text
    import json

    model_path, traj_path = example_paths("delta_3ruu", "delta_pick")
    traj = short_trajectory(traj_path, tmp_path)
    code, out, err = _run(capsys, "solve", model_path, traj, "--out", tmp_path / "q", "--quiet")
    assert code == EXIT_OK and out == "" and err == ""
    assert (tmp_path / "q" / "results.csv").is_file()
    code, out, err = _run(capsys, "solve", model_path, traj, "--out", tmp_path / "j", "--json")
    assert code == EXIT_OK, err
    d = json.loads(out)
    r = seapkm.solve(seapkm.load_model(model_path), seapkm.load_trajectory(traj))
    assert d["samples"] == len(r.t) and d["task"] == ["x", "y", "z"]
    peak = next(row for row in d["summary"] if row["label"] == "peak |u|")
    assert peak["unit"] == "N m" and abs(peak["value"] - np.abs(r.u).max()) < 1e-12 * np.abs(r.u).max()
    assert [a["name"] for a in d["actuators"]] == ["limb1", "limb2", "limb3"]
    assert all(a["type"] == "revolute" and a["units"]["force"] == "N m" for a in d["actuators"])
    code, out, _ = _run(capsys, "check", model_path, traj, "--json")
    d = json.loads(out)
    assert code == EXIT_OK and d["trajectory"]["ok"] is True and d["model"]["task"] == ["x", "y", "z"]
    assert len(d["trajectory"]["limbs"]) == 3
    # a failing trajectory: exit code 1, ok false with the message, still one JSON document
    far = _write(tmp_path / "far.yaml", {"seapkm": 1, "kind": "point-to-point", "rate": 50, "durations": [1.0],
                                         "waypoints": [[0, 0, 0], [0, 0, -0.6]]})
    code, out, _ = _run(capsys, "check", model_path, far, "--json")
    d = json.loads(out)
    assert code == EXIT_FAILED and d["trajectory"]["ok"] is False and "t = " in d["trajectory"]["error"]
    code, out, err = _run(capsys, "check", model_path, far, "--quiet")
    assert code == EXIT_FAILED and out == ""


@pytest.mark.parametrize("command", ["check", "solve", "simulate"])
def test_trajectory_of_another_model_is_an_input_error(tmp_path, capsys, command):
    """A hexapod trajectory (six coordinates) on the planar 3-RRR: exit 2 naming both sizes."""
    args = [command, os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"),
            os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")]
    if command != "check":
        args += ["--out", tmp_path / "out"]
    code, _, err = _run(capsys, *args)
    assert code == EXIT_INPUT
    line = _one_line_error(err, command)
    assert "6 task coordinates per sample" in line and "[x, y, c]" in line, line


@pytest.mark.parametrize("value", ["nan", "-5", "0.5"])
def test_max_condition_is_validated(tmp_path, capsys, value):
    code, _, err = _run(capsys, "solve", os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml"),
                        os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml"),
                        "--out", tmp_path / "out", "--max-condition", value)
    assert code == EXIT_INPUT
    assert "--max-condition" in _one_line_error(err, "solve")


def test_demo_runs_the_planar_example(tmp_path, capsys):
    """seapkm demo --example planar-3rrr: the figure-eight solved, the controllers compared, the
    report written (the report's browser checks run on the torso demo and every example model)."""
    code, out, _ = _run(capsys, "demo", "--example", "planar-3rrr", "--out", tmp_path / "demo")
    assert code == 0, out
    header = open(tmp_path / "demo" / "results.csv", encoding="utf-8").readline().strip().split(",")
    assert header[:4] == ["t", "x", "y", "c"] and "tau_3" in header and "tau_4" not in header
    assert (tmp_path / "demo" / "report.html").stat().st_size > 10_000
    assert "flatness" in out and "planar_3rrr_figure8.yaml" in out


def test_demo_rejects_an_unknown_example(capsys):
    with pytest.raises(SystemExit):
        _run(capsys, "demo", "--example", "hexapod9000")


def test_report_refuses_results_and_model_of_two_runs(tmp_path, capsys):
    """solve writes results.csv, model.yaml, then manifest.json with their hashes: a folder whose
    files no longer match (a kill between two renames, or a hand-copied model) is refused."""
    out = tmp_path / "out"
    model = os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")
    traj = os.path.join(ROOT, "examples", "trajectories", "planar_3rrr_circle.yaml")
    assert _run(capsys, "solve", model, traj, "--out", out)[0] == 0
    assert (out / "manifest.json").is_file()
    assert _run(capsys, "report", out)[0] == 0
    (out / "model.yaml").write_text(open(os.path.join(ROOT, "examples", "models", "planar_4rrr_redundant.yaml"),
                                         encoding="utf-8").read(), encoding="utf-8")
    code, _, err = _run(capsys, "report", out)
    assert code == EXIT_INPUT and "mixes outputs of two runs" in _one_line_error(err, "report")


def test_stale_temporaries_are_cleaned(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    stale = out / ".tmp-abc123"
    stale.write_text("half a file")
    os.utime(stale, (1e9, 1e9))
    model = os.path.join(ROOT, "examples", "models", "five_bar.yaml")
    traj = os.path.join(ROOT, "examples", "trajectories", "five_bar_circle.yaml")
    assert _run(capsys, "solve", model, traj, "--out", out)[0] == 0
    assert not stale.exists()
    assert sorted(p.name for p in out.iterdir()) == ["actuators.csv", "manifest.json", "model.yaml", "results.csv"]


def test_installed_package_ships_its_examples(tmp_path):
    """From an empty folder, the installed command (the .venv holds a non-editable install, as
    `pip install .` makes it) lists and copies the examples it ships with (CMakeLists.txt installs
    them into the package), they check out, and `seapkm demo` runs there."""
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    if not os.path.exists(exe):
        pytest.skip(f"no seapkm command next to {sys.executable}")
    env = {k: v for k, v in os.environ.items() if k != "SEAPKM_EXAMPLES"}
    run = lambda *a: subprocess.run([exe, *a], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    listing = run("examples")
    assert listing.returncode == 0 and "models/planar_3rrr.yaml" in listing.stdout, listing.stderr
    assert "site-packages" in listing.stdout or "examples" in listing.stdout
    copied = run("examples", "copy", "mine")
    assert copied.returncode == 0, copied.stderr
    assert (tmp_path / "mine" / "trajectories" / "torso_mocap.csv").is_file()
    check = run("check", "mine/models/five_bar.yaml", "mine/trajectories/five_bar_circle.yaml")
    assert check.returncode == 0 and "trajectory OK" in check.stdout, check.stderr
    again = run("examples", "copy", "mine")
    assert again.returncode == 3 and "exists already" in again.stderr
    # the demo runs from the same empty folder on the packaged torso example
    demo = run("demo", "--out", "demo")
    assert demo.returncode == 0, demo.stderr
    for name in ("results.csv", "model.yaml", "manifest.json", "report.html", "forces.png"):
        assert (tmp_path / "demo" / name).is_file(), name


def test_long_recording_streams_in_bounded_memory(tmp_path):
    """seapkm solve streams results.csv chunk by chunk: 10^5 torso samples (a 100 s session at
    1 kHz, a 150 MB file) with a peak RSS of the process far below what holding them took (about
    0.6 GB: 6.2 GB for 10^6 samples before streaming); measured 140 MB. Bound 350 MB."""
    peak_mb = solve_peak_rss_mb(tmp_path)
    assert peak_mb < 350, f"peak RSS {peak_mb:.0f} MB"
    with open(tmp_path / "out" / "results.csv", encoding="utf-8") as f:
        n_lines = sum(1 for _ in f)
    assert n_lines == 100_002  # header + 100001 samples
