"""Error cases: every failure is an exception with a message that says where and why, never silent
garbage. Solve errors name the sample, the time and the limb; file errors name the field path;
results.csv is written whole or not at all."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest
import yaml

import seapkm
from pkm_references import general_limb_model, torso_model, torso_sinusoid

# ----------------------------------------------------------------------------------------------
# solve errors


def test_unreachable_waypoint_raises_naming_time_sample_and_limb():
    """Torso, 2nd waypoint 1 m up: the legs run out of stroke part-way up; the error is raised
    at the first sample beyond the stroke and names it (index, time, limb, joint)."""
    model = torso_model()
    traj = seapkm.PointToPoint([[0] * 6, [0, 0, 1.0, 0, 0, 0]], [1.0], rate=100)
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.solve(model, traj)
    e = info.value
    msg = str(e)
    assert "t = " in msg and any(name in msg for name in model.limb_names), msg
    assert e.index is not None and 0 < e.index < len(traj.times())
    assert e.time == pytest.approx(traj.times()[e.index])
    assert f"sample {e.index}" in msg
    # the previous sample is still solvable: the failure is at the reported sample, not before
    seapkm.Solver(model).solve_task_batch(traj.derivatives(traj.times()[: e.index]))


def test_stroke_limit_exceeded_names_limb_and_joint():
    """A vertical move of 6 cm exceeds the torso's +-45 mm stroke: the message names the limb,
    the joint index and the limits."""
    model = torso_model()
    traj = seapkm.PointToPoint([[0] * 6, [0, 0, 0.06, 0, 0, 0]], [1.0], rate=100)
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.solve(model, traj)
    msg = str(info.value)
    assert "limit" in msg and "joint 2" in msg, msg
    assert any(f"limb {name}" in msg for name in model.limb_names), msg
    # leg lengths at the failing sample really are outside the stroke
    assert "-0.045" in msg and "0.045" in msg


def test_general_limb_out_of_reach_raises_naming_time_and_limb():
    model = general_limb_model()
    assert model.limb_is_ups == [False] + [True] * 5
    traj = seapkm.PointToPoint([[0] * 6, [0, 1.0, 0, 0, 0, 0]], [1.0], rate=100)
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.solve(model, traj, options=seapkm.SolverOptions(check_joint_limits=False))
    msg = str(info.value)
    assert "t = " in msg and "leg1" in msg, msg
    assert info.value.index is not None and info.value.time is not None


def same_sense_hexapod():
    """Every leg connected in the same rotational sense (platform anchor = base anchor + 60 deg):
    the actuator matrix is singular at home."""
    base, plat = [], []
    for c in (0.0, 120.0, 240.0):
        base += [c - 15.0, c + 15.0]
        plat += [c - 15.0 + 60.0, c + 15.0 + 60.0]
    return seapkm.gough_stewart(base_radius=0.25, base_angles=base, platform_radius=0.18,
                                platform_angles=plat, home_height=0.4)


def test_model_singular_at_home_is_rejected_with_condition_number():
    """The load-time topology check: locking the actuators must fix the platform (J_IK of full rank)."""
    with pytest.raises(seapkm.ModelError, match="condition number") as info:
        same_sense_hexapod()
    msg = str(info.value)
    assert "actuators" in msg and "free along the task direction" in msg, msg


def test_max_condition_option_fails_the_torso_naming_the_condition_number():
    """The torso's condition numbers are 10..100 (limb and actuation): a threshold of 10 fails."""
    model = torso_model()
    seapkm.solve(model, torso_sinusoid(1.0))  # fine with the default threshold
    with pytest.raises(seapkm.SolveError) as info:
        seapkm.solve(model, torso_sinusoid(1.0), options=seapkm.SolverOptions(max_condition=10))
    msg = str(info.value)
    assert "condition number" in msg and "t = " in msg, msg
    value = float(msg.split("condition number")[1].strip(" )(").split(")")[0])
    assert value > 10


@pytest.mark.parametrize("where", [(0, 0), (2, 3), (4, 5)])
def test_nan_in_task_input_raises_value_error(where):
    model = torso_model()
    x = np.zeros((5, 6))
    x[where] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        seapkm.Solver(model).solve_task(x)
    xs = np.zeros((3, 5, 6))
    xs[1][where] = np.inf
    with pytest.raises(ValueError, match="sample 1"):
        seapkm.Solver(model).solve_task_batch(xs)


# ----------------------------------------------------------------------------------------------
# malformed model files


def write_model(tmp_path, spec_or_text, name="model.yaml"):
    p = tmp_path / name
    p.write_text(spec_or_text if isinstance(spec_or_text, str) else yaml.safe_dump(spec_or_text))
    return str(p)


def torso_spec():
    return torso_model().to_dict()


def load_error(tmp_path, mutate) -> str:
    spec = torso_spec()
    mutate(spec)
    path = write_model(tmp_path, spec)
    with pytest.raises(seapkm.ModelError) as info:
        seapkm.load_model(path)
    msg = str(info.value)
    assert msg.startswith(path), msg  # names the file
    return msg


def test_model_file_with_bad_yaml_syntax_names_file_and_line(tmp_path):
    text = open(write_model(tmp_path, torso_spec())).read().replace("limbs:", "limbs: [", 1)
    path = write_model(tmp_path, text, "bad.yaml")
    with pytest.raises(seapkm.ModelError) as info:
        seapkm.load_model(path)
    assert path in str(info.value) and "YAML" in str(info.value) and "line" in str(info.value)


def test_model_file_unknown_top_level_field(tmp_path):
    msg = load_error(tmp_path, lambda s: s.update(colour="red"))
    assert "colour: unknown field" in msg


def test_model_file_axis_with_two_numbers(tmp_path):
    def mutate(s):
        s["limbs"][2]["joints"][4]["axis"] = [1.0, 0.0]

    assert "limbs[2].joints[4].axis: expected 3 numbers" in load_error(tmp_path, mutate)


def test_model_file_missing_actuated_flag(tmp_path):
    """A limb without an actuator is a passive limb; the six actuator entries then do not match."""
    msg = load_error(tmp_path, lambda s: s["limbs"][1]["joints"][2].pop("actuated"))
    assert "actuators.stiffness" in msg and "expected 5" in msg and "limbs[1] (leg2) has 0" in msg, msg


def test_model_file_two_actuated_joints(tmp_path):
    msg = load_error(tmp_path, lambda s: s["limbs"][3]["joints"][0].update(actuated=True))
    assert "expected 7" in msg and "limbs[3] (leg4) has 2" in msg, msg


def test_model_file_negative_stiffness(tmp_path):
    msg = load_error(tmp_path, lambda s: s["actuators"]["stiffness"].__setitem__(4, -6e4))
    assert "actuators" in msg and "stiffness" in msg and "4" in msg and "positive" in msg


def test_model_file_zero_motor_inertia(tmp_path):
    msg = load_error(tmp_path, lambda s: s["actuators"]["motor_inertia"].__setitem__(0, 0.0))
    assert "motor_inertia" in msg and "positive" in msg


@pytest.mark.parametrize("inertia,why", [
    ([[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 3e-3]], "triangle"),
    ([[-1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]], "semidefinite"),
    ([[1e-3, 2e-4, 0], [0, 1e-3, 0], [0, 0, 1e-3]], "symmetric"),
])
def test_model_file_non_physical_inertia_names_the_body(tmp_path, inertia, why):
    msg = load_error(tmp_path, lambda s: s["limbs"][3]["bodies"][1].update(inertia=inertia))
    assert "limbs[3].bodies[1].inertia" in msg, msg
    assert why in msg, msg


def test_model_file_wrong_number_of_limbs(tmp_path):
    def mutate(s):
        s["limbs"].pop()
        for v in s["actuators"].values():
            v.pop()

    msg = load_error(tmp_path, mutate)
    assert "limbs" in msg and "6" in msg and "5" in msg


@pytest.mark.parametrize("value", ["2026-13-45", "0b_", "2026-02-30"])
def test_model_file_scalar_that_its_yaml_type_cannot_hold(tmp_path, value):
    """A scalar that matches a YAML type's pattern but is not one (a date of month 13, a binary
    integer without digits): malformed YAML naming the file, never an internal error."""
    path = write_model(tmp_path, torso_spec())
    text = open(path, encoding="utf-8").read()
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + f"notes: {value}\n")
    with pytest.raises(seapkm.ModelError) as info:
        seapkm.load_model(path)
    msg = str(info.value)
    assert msg.startswith(path) and "malformed YAML" in msg and "cannot be read as its YAML type" in msg, msg


def test_model_file_unsupported_version(tmp_path):
    msg = load_error(tmp_path, lambda s: s.update(seapkm=2))
    assert "seapkm" in msg and "version" in msg


def test_model_file_limb_that_does_not_close_at_home(tmp_path):
    """The S centre moved 1 cm off the attachment point: the loop is open at home."""
    def mutate(s):
        for k in (3, 4, 5):
            s["limbs"][1]["joints"][k]["point"][0] += 0.01

    msg = load_error(tmp_path, mutate)
    assert "limbs[1]" in msg and "close" in msg


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_model_file_platform_shifted_a_tenth_of_a_millimetre(tmp_path, axis):
    """The platform frame 0.1 mm off along x, y or z: every limb's attachment point then misses
    its S centre by 0.1 mm (and an axis-only check would pass the limbs whose last axis is along
    the shift). The first limb is named with the distance."""
    def mutate(s):
        s["platform"]["position"][axis] += 1e-4

    msg = load_error(tmp_path, mutate)
    assert "limbs[0].attach" in msg and "0.0001 m" in msg and "spherical" in msg, msg


def test_attach_point_on_the_last_axis_but_off_the_s_centre(tmp_path):
    """Moved along the last S axis, the point still lies on that axis; it is not the S centre."""
    def mutate(s):
        limb = s["limbs"][2]
        e = np.asarray(limb["joints"][5]["axis"], float)
        limb["attach"] = (np.asarray(limb["attach"], float) + 0.002 * e / np.linalg.norm(e)).tolist()

    msg = load_error(tmp_path, mutate)
    assert "limbs[2].attach" in msg and "0.002 m" in msg, msg


def test_model_file_missing_platform_mass(tmp_path):
    msg = load_error(tmp_path, lambda s: s["platform"].pop("mass"))
    assert "platform.mass" in msg


# ----------------------------------------------------------------------------------------------
# malformed trajectory files


def traj_error(tmp_path, d) -> str:
    p = tmp_path / "traj.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(seapkm.TrajectoryError) as info:
        seapkm.load_trajectory(str(p))
    msg = str(info.value)
    assert msg.startswith(str(p)), msg
    return msg


SINUSOID = {"seapkm": 1, "kind": "sinusoid", "duration": 1.0, "rate": 100, "offset": [0] * 6,
            "amplitude": [0.01] * 6, "omega": [1.0] * 6, "phase": [0] * 6}
P2P = {"seapkm": 1, "kind": "point-to-point", "rate": 100,
       "waypoints": [[0] * 6, [0.01] * 6, [0] * 6], "durations": [1.0, 1.0]}


def test_trajectory_unknown_kind(tmp_path):
    assert "kind" in traj_error(tmp_path, {**SINUSOID, "kind": "spiral"})


def test_trajectory_wrong_length_amplitude(tmp_path):
    msg = traj_error(tmp_path, {**SINUSOID, "amplitude": [0.01] * 5})
    assert "amplitude: expected 6 numbers" in msg and "got 5" in msg


def test_trajectory_negative_duration(tmp_path):
    msg = traj_error(tmp_path, {**SINUSOID, "duration": -2.0})
    assert "duration" in msg and "positive" in msg
    msg = traj_error(tmp_path, {**P2P, "durations": [1.0, -1.0]})
    assert "durations[1]" in msg


def test_trajectory_waypoint_duration_count_mismatch(tmp_path):
    msg = traj_error(tmp_path, {**P2P, "durations": [1.0]})
    assert "durations" in msg and "2" in msg


def test_trajectory_unknown_field(tmp_path):
    assert "omegas" in traj_error(tmp_path, {**SINUSOID, "omegas": [1.0] * 6})


# ----------------------------------------------------------------------------------------------
# results.csv


def small_results():
    return seapkm.solve(torso_model(), torso_sinusoid(0.2))


CSV_KEYS = ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau")


def expected_columns(L=6):
    cols = ["t", "x", "y", "z", "a", "b", "c"]
    for i in range(1, L + 1):
        cols += [f"{k}_{i}" for k in CSV_KEYS]
    cols += [f"cond_J_{i}" for i in range(1, L + 1)] + ["cond_A"]
    return cols


def test_results_csv_header_and_round_trip(tmp_path):
    r = small_results()
    path = tmp_path / "results.csv"
    r.to_csv(str(path))
    with open(path) as f:
        header = f.readline().strip().split(",")
    assert header == expected_columns()
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (len(r.t), len(header))
    col = {name: data[:, i] for i, name in enumerate(header)}
    # written with 17 significant digits: read back bit for bit
    assert np.array_equal(col["t"], r.t)
    for j, name in enumerate("xyzabc"):
        assert np.array_equal(col[name], r.x[:, 0, j])
    for i in range(6):
        for key in ("theta", "dtheta", "d2theta", "u", "du", "d2u", "qm", "dqm", "d2qm", "tau"):
            assert np.array_equal(col[f"{key}_{i + 1}"], getattr(r, key)[:, i]), f"{key}_{i + 1}"
        assert np.array_equal(col[f"cond_J_{i + 1}"], r.limb_condition[:, i])
    assert np.array_equal(col["cond_A"], r.actuation_condition)


def test_results_csv_into_missing_directory_raises_and_writes_nothing(tmp_path):
    r = small_results()
    target = tmp_path / "missing" / "results.csv"
    with pytest.raises(OSError):
        r.to_csv(str(target))
    assert not (tmp_path / "missing").exists()
    assert list(tmp_path.iterdir()) == []


def test_results_csv_under_a_file_raises_and_writes_nothing(tmp_path):
    r = small_results()
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OSError):
        r.to_csv(str(tmp_path / "afile" / "results.csv"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_results_csv_into_read_only_directory_raises_and_writes_nothing(tmp_path):
    r = small_results()
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        if os.access(d, os.W_OK):
            pytest.skip("running with privileges that ignore directory permissions (root)")
        with pytest.raises(OSError):
            r.to_csv(str(d / "results.csv"))
        assert list(d.iterdir()) == []
    finally:
        d.chmod(stat.S_IRWXU)


def test_results_csv_failure_while_writing_leaves_old_file_and_no_partial_file(
    tmp_path, monkeypatch
):
    """A failure between writing and publishing the file (here: the final rename) leaves the old
    results.csv untouched and no temporary file behind."""
    r = small_results()
    path = tmp_path / "results.csv"
    path.write_text("old\n")
    import seapkm.io_utils as io_utils

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io_utils.os, "replace", broken_replace)
    with pytest.raises(OSError):
        r.to_csv(str(path))
    monkeypatch.undo()
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.csv"]

