"""The `samples` trajectory kind: a quintic smoothing-spline fit of sampled task coordinates."""

import warnings

import numpy as np
import pytest

import seapkm
from seapkm.samples_trajectory import NoisyTrajectoryWarning, SamplesTrajectory, estimate_noise

REFERENCE = seapkm.Sinusoid([0, 0, 0.01, 0, 0, 0], [0.01, 0.01, 0.01, 0.1, 0.15, 0.15],
                            [1.2, 1.5, 2.0, 1.0, 1.3, 0.9], [0, 0.4, 1.1, 0.3, 2.0, 1.7], 4.0, 200)


def write_csv(path, t, x, header="t,x,y,z,a,b,c"):
    np.savetxt(path, np.column_stack([t, x]), delimiter=",", header=header, comments="")


def test_exact_samples_reproduce_all_four_derivatives(tmp_path):
    t = np.arange(0, 4.0 + 1e-12, 1 / 200)
    x = REFERENCE.derivatives(t)[:, 0, :]
    write_csv(tmp_path / "m.csv", t, x)
    path = tmp_path / "traj.yaml"
    path.write_text("seapkm: 1\nkind: samples\nfile: m.csv\nrate: 100\n")
    traj = seapkm.load_trajectory(str(path))
    inner = np.linspace(0.5, 3.5, 50)  # away from the ends, where a spline's end conditions act
    got, want = traj.derivatives(inner), REFERENCE.derivatives(inner)
    for k in range(5):
        scale = np.abs(want[:, k]).max()
        err = np.abs(got[:, k] - want[:, k]).max() / scale
        # quintic interpolation error ~ h^(6-k) f^(6): measured 6e-16, 2e-13, 7e-11, 4e-8, 2e-5 at
        # h = 5 ms; the bounds leave a factor of 10-100
        assert err < [1e-12, 1e-10, 1e-8, 1e-6, 1e-4][k], (k, err)


def test_noise_estimate_recovers_the_added_noise():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 4, 2001)
    y = 0.1 * np.sin(t) + rng.normal(scale=1e-4, size=t.size)
    # the MAD estimate of 20000 samples is within 10 % of the true standard deviation
    assert estimate_noise(y) == pytest.approx(1e-4, rel=0.1)
    assert estimate_noise(0.1 * np.sin(t)) < 1e-8


def test_noisy_samples_warn_and_are_smoothed():
    rng = np.random.default_rng(2)
    t = np.linspace(0, 4, 801)
    clean = REFERENCE.derivatives(t)[:, 0, :]
    noisy = clean + rng.normal(scale=2e-4, size=clean.shape)
    with pytest.warns(NoisyTrajectoryWarning, match="noisy samples"):
        traj = SamplesTrajectory(t, noisy, rate=100)
    inner = np.linspace(0.5, 3.5, 50)
    fit = traj.derivatives(inner)[:, 0, :]
    # smoothing brings the fit closer to the clean signal than the raw noise level
    assert np.abs(fit - REFERENCE.derivatives(inner)[:, 0, :]).std() < 2e-4


def test_clean_samples_do_not_warn():
    t = np.linspace(0, 4, 801)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SamplesTrajectory(t, REFERENCE.derivatives(t)[:, 0, :], rate=100)


def test_samples_trajectory_solves_on_the_torso(tmp_path):
    model = seapkm.load_model("examples/models/recupera_torso.yaml")
    t = np.arange(0, 2.0 + 1e-12, 1 / 200)
    x = REFERENCE.derivatives(t)[:, 0, :]
    traj = SamplesTrajectory(t, x, rate=100)
    fitted = seapkm.solve(model, traj)
    exact = seapkm.solve(model, REFERENCE, times=fitted.t)
    inner = (fitted.t > 0.4) & (fitted.t < 1.6)
    # u is an algebraic function of x..x'': the fit's 1e-6 relative error carries over (1e-5 with margin)
    rel = np.abs(fitted.u[inner] - exact.u[inner]).max() / np.abs(exact.u).max()
    assert rel < 1e-5
    rel2 = np.abs(fitted.d2u[inner] - exact.d2u[inner]).max() / np.abs(exact.d2u).max()
    assert rel2 < 1e-2  # d2u needs the 4th derivative, fitted to ~1e-3


@pytest.mark.parametrize(
    "body, message",
    [
        ("file: missing.csv\nrate: 100\n", "cannot read"),
        ("rate: 100\n", "file: missing"),
        ("file: m.csv\n", "rate: missing"),
        ("file: m.csv\nrate: 100\ncolumns: [t, x, y, z, a, b, c, d]\n", "columns"),
        ("file: m.csv\nrate: 100\ncoordinates: [x, y]\ncolumns: [t, x, y, z]\n", "columns"),
        ("file: m.csv\nrate: 100\ncolumns: [time, x, y, z, a, b, c]\n", "column 'time'"),
        ("file: m.csv\nrate: 100\nduration: 50\n", "longer than the sampled data"),
        ("file: m.csv\nrate: 100\ndegree: 3\n", "degree"),
    ],
)
def test_bad_samples_files_name_the_field(tmp_path, body, message):
    t = np.linspace(0, 1, 50)
    write_csv(tmp_path / "m.csv", t, np.zeros((50, 6)))
    path = tmp_path / "traj.yaml"
    path.write_text("seapkm: 1\nkind: samples\n" + body)
    with pytest.raises(seapkm.TrajectoryError, match=message):
        seapkm.load_trajectory(str(path))


def test_non_increasing_times_are_rejected():
    t = np.linspace(0, 1, 20)
    t[7] = t[6]
    with pytest.raises(ValueError, match="increase strictly"):
        SamplesTrajectory(t, np.zeros((20, 6)), rate=10)


def test_cutoff_fit_of_the_shipped_mocap_recording_gives_a_meaningful_d2u():
    model = seapkm.load_model("examples/models/recupera_torso.yaml")
    fitted = seapkm.solve(model, seapkm.load_trajectory("examples/trajectories/torso_mocap.yaml"))
    clean = seapkm.solve(model, seapkm.load_trajectory("examples/trajectories/torso_sinusoid.yaml"), times=fitted.t)
    inner = (fitted.t > 0.3) & (fitted.t < 3.6)  # spline end effects within ~1 knot spacing of the ends
    # measured: u 0.03 %, du 0.8 %, d2u 8 % of their peaks with 2e-5 noise; an automatic smoothing
    # spline on the same data gives d2u errors of 200x the peak (the reason for the warning)
    for key, bound in (("u", 1e-3), ("du", 2e-2), ("d2u", 0.15), ("tau", 1e-3)):
        err = np.abs(getattr(fitted, key) - getattr(clean, key))[inner].max()
        assert err < bound * np.abs(getattr(clean, key)).max(), key


def test_cutoff_and_smoothing_are_exclusive():
    t = np.linspace(0, 1, 50)
    with pytest.raises(ValueError, match="cutoff"):
        SamplesTrajectory(t, np.zeros((50, 6)), rate=10, smoothing=1.0, cutoff=2.0)


@pytest.mark.parametrize("content,expect", [
    (b"\xff\xfe\x00binary\x00", "not UTF-8"),
    (b"", "empty"),
    (b"t,x,y,z,a,b,c\n", "no samples"),
    (b"t,x,y,z,a,b,c\n0,1,2\n", "row 2 has 3 columns"),
    (b"t,x,y,z,a,b,c\n0,0,0,0,0,0,0\nsecret-token,0,0,0,0,0,0\n", "row 3 is not all numbers"),
])
def test_hostile_samples_files_give_clean_errors_without_echoing_contents(tmp_path, content, expect):
    (tmp_path / "m.csv").write_bytes(content)
    (tmp_path / "t.yaml").write_text("seapkm: 1\nkind: samples\nfile: m.csv\nrate: 100\n", encoding="utf-8")
    with pytest.raises(seapkm.TrajectoryError) as info:
        seapkm.load_trajectory(tmp_path / "t.yaml")
    msg = str(info.value)
    assert expect in msg and "secret-token" not in msg and "\n" not in msg, msg


def test_samples_file_must_be_a_regular_file(tmp_path):
    (tmp_path / "t.yaml").write_text("seapkm: 1\nkind: samples\nfile: /dev/zero\nrate: 100\n", encoding="utf-8")
    with pytest.raises(seapkm.TrajectoryError, match="not a regular file"):
        seapkm.load_trajectory(tmp_path / "t.yaml")
    (tmp_path / "t.yaml").write_text(f"seapkm: 1\nkind: samples\nfile: {tmp_path}\nrate: 100\n", encoding="utf-8")
    with pytest.raises(seapkm.TrajectoryError, match="not a regular file"):
        seapkm.load_trajectory(tmp_path / "t.yaml")


def test_fast_csv_rows_are_the_characters_of_savetxt():
    """results.csv is formatted in C++ (seapkm.solve.format_csv_rows): the very characters of
    numpy.savetxt(fmt="%.17g"), over the whole double range and the special values."""
    import io

    from seapkm.solve import format_csv_rows

    rng = np.random.default_rng(7)
    a = rng.normal(size=(500, 9)) * 10.0 ** rng.integers(-300, 300, size=(500, 9))
    a = np.vstack([a, [0.1, -0.0, 0.0, 5e-324, np.inf, -np.inf, np.nan, 1.0, -2.5]])
    ref = io.StringIO()
    np.savetxt(ref, a, delimiter=",", fmt="%.17g")
    assert format_csv_rows(a) == ref.getvalue()
    assert np.array_equal(np.loadtxt(io.StringIO(format_csv_rows(a[:-1])), delimiter=","), a[:-1])


@pytest.mark.parametrize("threads", [1, 2, 3, 7])
def test_fast_csv_rows_split_over_threads_are_the_same_bytes(threads):
    """The rows are formatted in blocks on several threads and joined in order: any thread count
    gives the bytes of one thread, including block boundaries that do not divide the row count."""
    from seapkm import _core

    rng = np.random.default_rng(3)
    a = rng.normal(size=(2_000 * threads + 13, 11)) * 10.0 ** rng.integers(-20, 20, size=(1, 11))
    assert _core._format_csv_rows(a, threads=threads) == _core._format_csv_rows(a, threads=1)
    assert _core._format_csv_rows(a, threads=threads).count(b"\n") == a.shape[0]
    with pytest.raises(ValueError, match="threads"):
        _core._format_csv_rows(a, threads=-1)
