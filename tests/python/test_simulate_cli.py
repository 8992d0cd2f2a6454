"""`seapkm simulate` and `seapkm export-mjcf` (in-process through seapkm.cli.main). Runtime: about 6 s."""

import os

import numpy as np
import pytest

from seapkm.cli import main

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
REHAB = os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")
PLANAR = {
    # model, trajectory, task coordinates, offset (one value per task coordinate), its pos / rot error
    "planar_3rrr": ("planar_3rrr_circle", ["x", "y", "c"], ["0.002", "0", "0.01"], 2e-3, 1e-2),
    "five_bar": ("five_bar_circle", ["x", "y"], ["0.001", "-0.001"], np.sqrt(2) * 1e-3, 0.0),
}


def _planar(name):
    traj, task, offset, pos, rot = PLANAR[name]
    return (os.path.join(ROOT, "examples", "models", f"{name}.yaml"),
            os.path.join(ROOT, "examples", "trajectories", f"{traj}.yaml"), task, offset, pos, rot)


def _read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


@pytest.mark.parametrize("controller", ["sea-feedforward", "rigid-feedforward", "pd", "flatness"])
def test_simulate_writes_tracking_csv_and_prints_the_maximum_errors(tmp_path, capsys, controller):
    out = tmp_path / "sim"
    code = main(["simulate", MODEL, REHAB, "--controller", controller, "--duration", "0.1", "--rate", "100",
                 "--mass-scale", "1.05", "--offset", "0.001", "0", "0", "0", "0.005", "0", "--out", str(out)])
    assert code == 0
    header, data = _read_csv(out / "tracking.csv")
    assert header[:3] == ["t", "pos_err", "rot_err"]
    for name in ("r_x", "quat_w", "omega_x", "v_z", "qm_6", "dqm_1", "tau_3", "u_2", "a"):
        assert name in header
    assert data.shape == (11, len(header))
    assert np.allclose(data[:, 0], np.arange(11) / 100.0)
    printed = capsys.readouterr().out
    line = next(l for l in printed.splitlines() if "max position error" in l)
    assert float(line.split()[3]) == pytest.approx(data[:, 1].max(), rel=1e-4)
    # the offset shows in the first row: 1 mm and 0.005 rad
    assert data[0, 1] == pytest.approx(1e-3, rel=1e-9)
    assert data[0, 2] == pytest.approx(5e-3, rel=1e-6)


@pytest.mark.parametrize("name", list(PLANAR))
@pytest.mark.parametrize("controller", ["sea-feedforward", "flatness"])
def test_simulate_runs_models_of_fewer_task_coordinates(tmp_path, capsys, name, controller):
    """The 3-RRR (x, y, c; 3 actuators) and the five-bar (x, y; 2 actuators): --offset takes one value
    per task coordinate, tracking.csv has the model's task columns and one column per actuator."""
    model, traj, task, offset, pos, rot = _planar(name)
    out = tmp_path / "sim"
    code = main(["simulate", model, traj, "--controller", controller, "--duration", "0.2", "--rate", "100",
                 "--offset", *offset, "--out", str(out)])
    assert code == 0
    header, data = _read_csv(out / "tracking.csv")
    n = len(task)
    assert header[:3 + n] == ["t", "pos_err", "rot_err", *task]
    assert [f"d{c}" for c in task] == header[3 + n:3 + 2 * n]
    for name_ in (f"qm_{n}", f"dqm_{n}", f"tau_{n}", f"u_{n}", "r_x", "quat_w", "omega_z", "v_y"):
        assert name_ in header
    assert f"qm_{n + 1}" not in header and "a" not in header
    assert data.shape == (21, len(header))
    # the offset shows in the first row
    assert data[0, 1] == pytest.approx(pos, rel=1e-9)
    assert data[0, 2] == pytest.approx(rot, rel=1e-9, abs=1e-15)
    assert data[0, 3:3 + n] - data[0, header.index(f"{task[0]}_ref"):][:n] == pytest.approx(
        [float(v) for v in offset], abs=1e-15)
    printed = capsys.readouterr().out
    line = next(l for l in printed.splitlines() if "max position error" in l)
    assert float(line.split()[3]) == pytest.approx(data[:, 1].max(), rel=1e-4)
    if controller == "flatness":
        # poles at -30 rad/s: by 0.2 s the error is below half the offset (measured 40 %)
        assert data[-1, 1] < 0.5 * data[0, 1]


def test_simulate_wants_one_offset_per_task_coordinate(tmp_path, capsys):
    model, traj, _, _, _, _ = _planar("planar_3rrr")
    code = main(["simulate", model, traj, "--offset", "0.001", "0", "0", "0", "0", "0", "--out", str(tmp_path / "x")])
    assert code == 2
    err = capsys.readouterr().err
    assert "--offset" in err and "3" in err


@pytest.mark.parametrize("argv, message", [
    (["--controller", "nonsense"], "invalid choice"),
    (["--mass-scale", "-1"], "--mass-scale"),
    (["--duration", "0"], "--duration"),
    (["--offset", "1", "2"], "--offset"),
])
def test_simulate_rejects_bad_options_with_exit_code_2(tmp_path, capsys, argv, message):
    try:
        code = main(["simulate", MODEL, REHAB, "--out", str(tmp_path / "x"), *argv])
    except SystemExit as e:  # argparse errors
        code = e.code
    assert code == 2
    assert message in capsys.readouterr().err


def test_export_mjcf_writes_a_model_mujoco_compiles(tmp_path, capsys):
    mujoco = pytest.importorskip("mujoco")
    pytest.importorskip("seapkm.mjcf")
    for sea, nu_dofs in ((False, 24), (True, 30)):
        path = tmp_path / f"torso_{sea}.xml"
        argv = ["export-mjcf", MODEL, "--out", str(path)] + (["--sea"] if sea else [])
        assert main(argv) == 0
        m = mujoco.MjModel.from_xml_path(str(path))
        # 6 legs x (U, P) = 18 joints + free platform (6) [+ 6 motor joints with --sea]
        assert m.nv == nu_dofs and m.nu == 6
    assert "wrote" in capsys.readouterr().out


def test_plot_tracking_writes_a_png_comparing_controllers(tmp_path):
    from seapkm import load_model, load_trajectory
    from seapkm.simulate import plot_tracking, simulate

    model, traj = load_model(MODEL), load_trajectory(REHAB)
    sims = {name: simulate(model, traj, name, duration=0.05, rate=200) for name in ("sea-feedforward", "rigid-feedforward")}
    path = tmp_path / "errors.png"
    plot_tracking(sims, str(path), title="torso")
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_force_limit_events_reach_the_report(tmp_path, capsys):
    """--force-limit: saturation.csv lists every clipped control tick and actuator (in the manifest),
    `seapkm report` counts them; tau in tracking.csv is at the limit where an event says so; a broken
    file is refused naming its line, a changed one through the manifest."""
    import json

    from seapkm.io_utils import write_manifest

    model, traj, _, offset, _, _ = _planar("planar_3rrr")
    out = tmp_path / "sim"
    code = main(["simulate", model, traj, "--controller", "flatness", "--offset", *offset, "--duration", "0.3",
                 "--force-limit", "0.5", "--json", "--out", str(out)])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    header, events = _read_csv(out / "saturation.csv")
    assert header == ["t", "actuator", "limit"]
    ticks = np.unique(events[:, 0])
    assert len(ticks) == summary["saturated_ticks"] > 0
    assert np.all(events[:, 2] == 0.5) and set(events[:, 1].astype(int)) <= {1, 2, 3}
    manifest = json.loads((out / "manifest.json").read_text())
    assert "saturation.csv" in json.dumps(manifest)
    # the output samples (200 Hz here) that are control ticks with an event carry tau at the limit
    th, track = _read_csv(out / "tracking.csv")
    for t, i, lim in events:
        row = np.flatnonzero(np.isclose(track[:, 0], t, atol=1e-12, rtol=0))
        if len(row):
            assert abs(track[row[0], th.index(f"tau_{int(i)}")]) == pytest.approx(lim, rel=1e-12)
    assert main(["report", str(out)]) == 0
    html = (out / "report.html").read_text()
    assert "control ticks clipped at the motor force limit" in html
    assert f'"value":{float(len(ticks))}' in html.replace(" ", "")
    # hostile: a broken line, then the manifest no longer matching
    text = (out / "saturation.csv").read_text()
    (out / "saturation.csv").write_text(text + "0.1,9,0.5\n")
    write_manifest(str(out), ["tracking.csv", "model.yaml", "saturation.csv"])
    capsys.readouterr()
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err
    assert "saturation.csv, line" in err and "actuator 1..3" in err
    (out / "saturation.csv").write_text(text.replace("0.5", "0.6", 1))
    assert main(["report", str(out)]) == 2
    assert "saturation.csv" in capsys.readouterr().err
