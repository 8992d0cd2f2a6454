"""`seapkm simulate` and `seapkm export-mjcf` (in-process through seapkm.cli.main). Runtime: about 4 s."""

import os

import numpy as np
import pytest

from seapkm.cli import main

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
MODEL = os.path.join(ROOT, "examples", "models", "recupera_torso.yaml")
REHAB = os.path.join(ROOT, "examples", "trajectories", "torso_rehab.yaml")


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
