"""Trajectories from sampled task coordinates (motion capture, a planner): a CSV fitted by a
quintic smoothing spline per coordinate.

Degree 5 makes the fit C^4 (the fourth derivative is continuous and piecewise linear), the least
the inverse dynamics' second derivative d2u needs. Noise is amplified by each derivative, so
the fit smooths: ``smoothing`` is FITPACK's s per coordinate (sum of squared residuals allowed);
by default it is N * sigma^2 with the noise level sigma estimated from the data's third
differences, and a warning says when the data is too noisy for a meaningful d2u. For noisy data
give ``cutoff`` (Hz) instead: a least-squares quintic spline on uniform knots spaced
1 / (2 cutoff) apart, which passes motion below the cutoff and keeps the fourth derivative of the
noise small (a regression spline acts as a low-pass filter).
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from seapkm._validate import as_number, fail
from seapkm.trajectory import TASK_NAMES, Trajectory

__all__ = ["SamplesTrajectory", "NoisyTrajectoryWarning", "estimate_noise"]


class NoisyTrajectoryWarning(UserWarning):
    """The sampled trajectory is noisy: its fourth derivative (hence d2u) depends on the smoothing."""


def estimate_noise(y: np.ndarray) -> float:
    """Noise standard deviation of densely sampled smooth data with additive white noise.

    Third differences remove a locally cubic signal; for white noise their variance is 20 sigma^2.
    The median absolute deviation keeps the estimate robust to a few outliers.
    """
    d3 = np.diff(y, 3)
    if d3.size < 3:
        return 0.0
    mad = np.median(np.abs(d3 - np.median(d3)))
    return float(mad / 0.6745 / np.sqrt(20.0))


MAX_CSV_BYTES = 1 << 30  # 1 GiB: ~10^7 rows of 7 columns in full precision


def read_samples_csv(path: str):
    """(header names, (N, C) float array) of a samples CSV, or a ValueError naming the file and
    row. Only regular files of at most MAX_CSV_BYTES are read, and no error quotes their contents
    (a wrong path, e.g. to /dev/zero or /etc/passwd, must not stream or leak)."""
    import stat

    try:
        st = os.stat(path)
    except OSError as e:
        fail("file", f"cannot read {path} ({e.strerror})")
    if not stat.S_ISREG(st.st_mode):
        fail("file", f"{path} is not a regular file")
    if st.st_size > MAX_CSV_BYTES:
        fail("file", f"{path} is {st.st_size / 2**30:.1f} GiB, above the 1 GiB limit of a samples file")
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        fail("file", f"cannot read {path} ({e.strerror})")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        fail("file", f"{path} is not UTF-8 text (byte {e.start})")
    lines = text.splitlines()
    if not lines:
        fail("file", f"{path} is empty (expected a header row and samples)")
    header = [h.strip() for h in lines[0].split(",")]
    rows = [line for line in lines[1:] if line.strip()]
    if not rows:
        fail("file", f"{path} has a header but no samples")
    try:  # fast path; on any problem the loop below finds the row and says what is wrong with it
        import io

        data = np.loadtxt(io.StringIO("\n".join(rows)), delimiter=",", ndmin=2)
        if data.shape == (len(rows), len(header)):
            return header, data
    except ValueError:
        pass
    data = np.empty((len(rows), len(header)))
    for i, line in enumerate(rows):
        cells = line.split(",")
        if len(cells) != len(header):
            fail("file", f"{path}: row {i + 2} has {len(cells)} columns, the header {len(header)}")
        try:
            data[i] = [float(c) for c in cells]
        except ValueError:
            fail("file", f"{path}: row {i + 2} is not all numbers")
    return header, data


class SamplesTrajectory(Trajectory):
    """Quintic smoothing-spline fit of sampled task coordinates.

    Parameters: t (N,) strictly increasing sample times, x (N, dof) task coordinates (dof 1..6),
    rate of the output samples, duration (default: the data's time span, starting at t = 0 of the
    output relative to the first sample), smoothing (None = automatic, a number or one per
    coordinate), coordinates (names, optional).
    """

    kind = "samples"

    # noise above this (m or rad) makes the fourth derivative of a fit unreliable at typical rates
    NOISE_WARNING = 1e-5
    # below this the data is taken as exact (interpolated)
    NOISE_FLOOR = 1e-7

    def __init__(self, t, x, rate, duration=None, smoothing=None, source="samples", cutoff=None, coordinates=None):
        from scipy.interpolate import UnivariateSpline, make_lsq_spline

        t = np.asarray(t, dtype=float)
        x = np.asarray(x, dtype=float)
        if t.ndim != 1 or x.ndim != 2 or x.shape[0] != t.size or not 1 <= x.shape[1] <= 6:
            fail(source, f"expected N times and (N, dof) task coordinates (dof 1..6), got {t.shape} and {x.shape}")
        n = x.shape[1]
        self.dof = n
        self.coordinates = None if coordinates is None else list(coordinates)
        names = self.coordinates or (list(TASK_NAMES) if n == 6 else [f"coordinate {j + 1}" for j in range(n)])
        if t.size < 8:
            fail(source, f"need at least 8 samples for a quintic spline fit, got {t.size}")
        if not np.all(np.isfinite(t)) or not np.all(np.isfinite(x)):
            row = int(np.argwhere(~(np.isfinite(t)[:, None] & np.isfinite(x)))[0][0])
            fail(source, f"non-finite value in row {row + 1}")
        dt = np.diff(t)
        if np.any(dt <= 0):
            row = int(np.argmax(dt <= 0)) + 1
            fail(source, f"times must increase strictly (row {row + 1}, t = {t[row]:g})")
        self.rate = as_number(rate, "rate", positive=True)
        span = float(t[-1] - t[0])
        self.duration = span if duration is None else as_number(duration, "duration", positive=True)
        if self.duration > span + 1e-12:
            fail("duration", f"{self.duration:g} s is longer than the sampled data ({span:g} s)")
        self.t0 = float(t[0])
        # the data as given, for the plausibility checks (seapkm.plausibility: spectrum, jumps)
        self.sample_times, self.sample_values, self.names, self.source = t, x, names, source
        if smoothing is not None and cutoff is not None:
            fail("cutoff", "give either smoothing or cutoff, not both")
        self.cutoff = None if cutoff is None else as_number(cutoff, "cutoff", positive=True)
        if smoothing is None:
            s = [None] * n
        else:
            s = list(np.broadcast_to(np.asarray(smoothing, dtype=float), (n,)))
        self.noise = np.array([estimate_noise(x[:, j]) for j in range(n)])
        self.smoothing = np.zeros(n)
        self.splines = []
        if self.cutoff is not None:
            spacing = 1.0 / (2.0 * self.cutoff)
            n_inner = int(np.floor((t[-1] - t[0]) / spacing))
            if n_inner < 1:
                fail("cutoff", f"{self.cutoff:g} Hz is too low for {t[-1] - t[0]:g} s of data")
            inner = np.linspace(t[0], t[-1], n_inner + 1)[1:-1]
            knots = np.concatenate([[t[0]] * 6, inner, [t[-1]] * 6])
            self.splines = [make_lsq_spline(t, x[:, j], knots, k=5) for j in range(n)]
            return
        for j in range(n):
            sj = s[j]
            if sj is None:
                # below a sensor's resolution the estimate sees the signal, not noise: interpolate
                sj = t.size * self.noise[j] ** 2 if self.noise[j] > self.NOISE_FLOOR else 0.0
            self.smoothing[j] = sj
            self.splines.append(UnivariateSpline(t, x[:, j], k=5, s=sj))
        noisy = [names[j] for j in range(n) if self.noise[j] > self.NOISE_WARNING]
        if noisy and smoothing is None:
            warnings.warn(
                f"{source}: noisy samples in {', '.join(noisy)} (estimated noise "
                f"{', '.join(f'{self.noise[j]:.2g}' for j in range(n) if self.noise[j] > self.NOISE_WARNING)}); "
                "the fitted fourth derivative and hence d2u and tau depend on the smoothing — check the plots "
                "or give a cutoff frequency (cutoff: Hz) for a low-pass regression spline",
                NoisyTrajectoryWarning,
                stacklevel=2,
            )

    def derivatives(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float)) + self.t0
        out = np.empty((t.size, 5, self.dof))
        for j, spline in enumerate(self.splines):
            for k in range(5):
                out[:, k, j] = spline(t, nu=k) if hasattr(spline, "get_knots") else spline(t, k)
        return out

    @classmethod
    def from_dict(cls, d: dict, base_dir: str = ".") -> "SamplesTrajectory":
        if "file" not in d:
            fail("file", "missing (a CSV of sample times and task coordinates)")
        if "rate" not in d:
            fail("rate", "missing")
        path = d["file"]
        if not isinstance(path, str):
            fail("file", "expected a path")
        if not os.path.isabs(path):
            path = os.path.join(base_dir, path)
        from seapkm.trajectory import parse_coordinates

        coordinates = None if d.get("coordinates") is None else parse_coordinates(d["coordinates"], None)
        columns = d.get("columns", ["t", *(coordinates or TASK_NAMES)])
        n_cols = 1 + (len(coordinates) if coordinates else 6) if "columns" not in d or coordinates else None
        if (not isinstance(columns, list) or not 2 <= len(columns) <= 7
                or not all(isinstance(c, str) for c in columns) or (n_cols is not None and len(columns) != n_cols)):
            fail("columns", "expected the time column's name then one name per task coordinate "
                 f"({'1 + ' + str(len(coordinates)) if coordinates else '2 to 7'} names)")
        if "degree" in d and d["degree"] != 5:
            fail("degree", "only quintic (degree 5) fits are supported: C^4 is needed for d2u")
        header, data = read_samples_csv(path)
        header = [h.strip() for h in header]
        idx = []
        for c in columns:
            if c not in header:
                fail("columns", f"column {c!r} not in {path} (header: {', '.join(header)})")
            idx.append(header.index(c))
        return cls(data[:, idx[0]], data[:, idx[1:]], d["rate"], d.get("duration"), d.get("smoothing"),
                   source=os.path.basename(path), cutoff=d.get("cutoff"), coordinates=coordinates)

    def to_dict(self) -> dict:
        d = {"seapkm": 1, "kind": self.kind, "rate": self.rate, "duration": self.duration}
        if self.coordinates is not None:
            d["coordinates"] = list(self.coordinates)
        if self.cutoff is not None:
            d["cutoff"] = self.cutoff
        else:
            d["smoothing"] = self.smoothing.tolist()
        return d
