"""Plausibility warnings (docs/reliability.md): results that are valid numbers but unlikely to be
what the user meant or what the hardware can do. Warnings, not errors (`seapkm solve --strict`
makes them errors):

- a spring deflection |q_m - theta| beyond the model's `actuators.stroke`;
- a motor force |tau| beyond `actuators.force_limit`;
- a limb or actuation condition number above WARN_CONDITION (1e4: forces then carry four digits
  less than the model; the hard threshold, SolverOptions.max_condition, defaults to 1e8);
- a model that looks like millimetres (the platform more than MM_HINT_M = 20 m from the origin);
- a trajectory whose motion is too fast for its output rate: a sinusoid, or the effective
  frequency of a point-to-point segment, above NYQUIST_FRACTION (0.2) of the Nyquist frequency
  rate / 2 (fewer than 10 output samples per period);
- a samples CSV with more than TOP_BAND_ENERGY (0.1 %) of its detrended energy, and an RMS above
  SamplesTrajectory.NOISE_WARNING (1e-5 m or rad), in the top half of its own band (above half
  its Nyquist frequency: under-sampled motion or noise) or above NYQUIST_FRACTION of the output
  rate's Nyquist frequency, as far as the fit passes it (below its cutoff);
- a samples CSV that jumps (a step, or a kink finer than the sampling): a fifth difference more
  than JUMP_SIGMAS (8) robust standard deviations from the median, named with its time.

The thresholds and why: docs/reliability.md, "Plausibility warnings".
"""

from __future__ import annotations

import numpy as np

__all__ = ["WARN_CONDITION", "NYQUIST_FRACTION", "TOP_BAND_ENERGY", "JUMP_SIGMAS", "model_warnings",
           "result_warnings", "trajectory_warnings", "sample_jumps", "band_fractions"]

WARN_CONDITION = 1e4
MM_HINT_M = 20.0
# motion above this fraction of the output rate's Nyquist frequency (rate / 2) has fewer than 10
# samples per period: straight lines between the results then miss up to 1 - cos(pi / 10) = 4.9 %
# of a peak, and a controller reading them at that rate sees a distorted motion
NYQUIST_FRACTION = 0.2
# share of a samples CSV's (linearly detrended) energy in a band that should hold almost nothing
TOP_BAND_ENERGY = 1e-3
# a fifth difference this many robust standard deviations (1.4826 MAD) from the median is a jump
JUMP_SIGMAS = 8.0
# the jump test's floor on that deviation: SamplesTrajectory.NOISE_FLOOR (1e-7 m or rad, data
# taken as exact below it) times sqrt(252), the fifth difference's gain on white noise
JUMP_FLOOR = 1e-7 * np.sqrt(252.0)


def _blend_omega() -> float:
    """The point-to-point blend s(tau) of seapkm.trajectory moves like a sinusoid of angular
    frequency (integral of s4^2 / integral of s2^2)^(1/4) over [0, 1] (s2, s4 its second and
    fourth derivatives; exact for a sinusoid): a segment of T s then moves at that / (2 pi T) Hz."""
    from seapkm.trajectory import _BLEND

    s2, s4 = _BLEND.deriv(2), _BLEND.deriv(4)
    i2, i4 = (s2 ** 2).integ(), (s4 ** 2).integ()
    return float(((i4(1) - i4(0)) / (i2(1) - i2(0))) ** 0.25)


BLEND_OMEGA = _blend_omega()  # about 8.27


def model_warnings(model) -> list[str]:
    """Warnings about the model alone."""
    out = []
    r = float(np.linalg.norm(model.platform_home[:3, 3]))
    if r > MM_HINT_M:
        out.append(f"platform.position: the platform is {r:g} m from the origin: is the model in millimetres? "
                   "seapkm models are in SI units (m, kg)")
    return out


def result_warnings(model, results) -> list[str]:
    """Warnings about a solve (Results or the streamed ResultsSummary: only extrema are read)."""
    out = []
    names = model.actuator_names
    for key, limit, what in (("deflection", model.stroke, "spring deflection |q_m - theta|"),
                             ("tau", model.force_limit, "motor force |tau|")):
        if limit is None:
            continue
        peak = np.abs(np.asarray(getattr(results, key))).max(axis=0)
        for i in np.flatnonzero(peak > limit):
            field = "stroke" if key == "deflection" else "force_limit"
            out.append(f"actuator {i + 1} ({names[i]}): peak {what} {peak[i]:.4g} beyond actuators.{field} "
                       f"{limit[i]:.4g}")
    cond_limb = float(np.max(results.limb_condition))
    cond_act = float(np.max(results.actuation_condition))
    for label, value in (("limb Jacobian", cond_limb), ("actuation matrix", cond_act)):
        if value > WARN_CONDITION:
            out.append(f"worst {label} condition number {value:.3g} above {WARN_CONDITION:g}: the forces lose about "
                       f"{np.log10(value):.0f} digits to it (near a singularity)")
    return out


def _names(traj) -> list[str]:
    from seapkm.trajectory import TASK_NAMES

    if getattr(traj, "names", None):
        return list(traj.names)
    if getattr(traj, "coordinates", None):
        return list(traj.coordinates)
    return list(TASK_NAMES) if traj.dof == 6 else [f"coordinate {j + 1}" for j in range(traj.dof)]


def trajectory_warnings(traj) -> list[str]:
    """Warnings about a trajectory alone (before a solve): motion near the output rate's Nyquist
    limit (every kind), and for a samples CSV content near its own Nyquist limit and jumps."""
    out = []
    limit = NYQUIST_FRACTION * traj.rate / 2.0
    names = _names(traj)
    kind = getattr(traj, "kind", "")
    if kind == "sinusoid":
        for j in range(traj.dof):
            f = abs(float(traj.omega[j])) / (2.0 * np.pi)
            if traj.amplitude[j] != 0 and f > limit:
                out.append(f"omega[{j}] ({names[j]}): {f:.4g} Hz is above {NYQUIST_FRACTION:g} x the Nyquist "
                           f"frequency of rate {traj.rate:g} samples/s ({limit:.4g} Hz; {traj.rate / f:.3g} samples "
                           "per period): raise the rate, or check omega (rad/s, not Hz)")
    elif kind == "point-to-point":
        for i, T in enumerate(np.asarray(traj.durations, float)):
            f = BLEND_OMEGA / (2.0 * np.pi * T)
            if np.any(traj.waypoints[i + 1] != traj.waypoints[i]) and f > limit:
                out.append(f"durations[{i}]: the {T:.4g} s segment moves at about {f:.3g} Hz, above "
                           f"{NYQUIST_FRACTION:g} x the Nyquist frequency of rate {traj.rate:g} samples/s "
                           f"({limit:.4g} Hz): raise the rate or lengthen the segment")
    elif kind == "samples" and getattr(traj, "sample_values", None) is not None:
        out += _samples_warnings(traj, names, limit)
    return out


def band_fractions(t, x, bands):
    """(share, rms) of each column's energy in each band (lo, hi] Hz, both (len(bands), C): share
    of the total and root mean square of the part in the band (Parseval), from Welch's averaged
    periodogram (Hann windows of up to 8192 samples overlapping by half, each linearly detrended),
    at most 256 of them spread over a long recording; the data taken as uniformly sampled at
    1 / median(dt); a constant column has 0 everywhere."""
    t = np.asarray(t, float)
    x = np.asarray(x, float).reshape(t.size, -1)
    fs = 1.0 / float(np.median(np.diff(t)))
    n = min(t.size, 8192)
    step = max(n // 2, 1)
    starts = np.arange(0, t.size - n + 1, step)
    if starts.size > 256:  # a long recording: 256 segments spread over it are enough for a share
        starts = starts[np.linspace(0, starts.size - 1, 256).astype(int)]
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)  # periodic Hann
    ramp = np.arange(n) - (n - 1) / 2.0
    power = np.zeros((n // 2 + 1, x.shape[1]))
    batch = max(1, (1 << 21) // (n * x.shape[1]))  # segments at a time: at most 16 MB of them
    for lo in range(0, starts.size, batch):
        seg = np.stack([x[s:s + n] for s in starts[lo:lo + batch]])  # (S, n, C)
        seg = seg - seg.mean(axis=1, keepdims=True)
        slope = (ramp[None, :, None] * seg).sum(axis=1, keepdims=True) / (ramp ** 2).sum()
        seg = (seg - slope * ramp[None, :, None]) * window[None, :, None]
        power += (np.abs(np.fft.rfft(seg, axis=1)) ** 2).sum(axis=0)
    power[1:(n + 1) // 2] *= 2.0  # one-sided: every bin but 0 (and n/2 for even n) stands for two
    f = np.fft.rfftfreq(n, 1.0 / fs)
    total = power.sum(axis=0)
    safe = np.where(total > 0, total, 1.0)
    share = np.zeros((len(bands), x.shape[1]))
    rms = np.zeros((len(bands), x.shape[1]))
    for b, (lo, hi) in enumerate(bands):
        part = power[(f > lo) & (f <= hi)].sum(axis=0)
        share[b] = np.where(total > 0, part / safe, 0.0)
        rms[b] = np.sqrt(part / (starts.size * n * (window ** 2).sum()))
    return share, rms


def sample_jumps(t, y, max_events: int = 3):
    """([(time, change, sigmas)] of the worst jumps of one sampled coordinate y(t), at most
    max_events, worst first; the number of jumps). A jump is a fifth difference further than
    JUMP_SIGMAS robust standard deviations (1.4826 MAD, at least JUMP_FLOOR) from their median; for
    smooth data the fifth difference is dt^5 times the fifth derivative, for white noise sqrt(252)
    times its deviation. A step between samples s-1 and s gives the fifth differences starting at
    s-5 .. s-1 the coefficients 1, -4, 6, -4, 1 times the step: the largest starts at s-3, so the
    time named is the middle of samples j+2 and j+3 of the largest difference j, and the change
    is y between them."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.size < 12:
        return [], 0
    d5 = np.diff(y, 5)
    dev = np.abs(d5 - np.median(d5))
    sigma = max(1.4826 * float(np.median(dev)), JUMP_FLOOR)
    idx = np.flatnonzero(dev > JUMP_SIGMAS * sigma)
    if idx.size == 0:
        return [], 0
    groups = np.split(idx, np.flatnonzero(np.diff(idx) > 5) + 1)  # one step flags up to 5 neighbours
    events = []
    for g in groups:
        j = int(g[np.argmax(dev[g])])
        s = j + 3
        events.append((0.5 * (t[s - 1] + t[s]), float(y[s] - y[s - 1]), float(dev[j] / sigma)))
    events.sort(key=lambda e: -e[2])
    return events[:max_events], len(events)


def _samples_warnings(traj, names, limit) -> list[str]:
    out = []
    t, x = traj.sample_times, traj.sample_values
    fs = 1.0 / float(np.median(np.diff(t)))
    nyq = fs / 2.0
    upper = nyq if traj.cutoff is None else min(nyq, float(traj.cutoff))  # what the fit passes
    frac, rms = band_fractions(t, x, [(nyq / 2.0, nyq), (limit, upper)])
    # white noise below the noise warning's level is not motion (a coordinate at rest)
    floor = traj.NOISE_WARNING
    src = traj.source
    for j in range(x.shape[1]):
        top = upper > nyq / 2.0 and frac[0, j] > TOP_BAND_ENERGY and rms[0, j] > floor
        if top:
            out.append(f"{src}: {names[j]}: {100 * frac[0, j]:.3g} % of the signal's energy is above {nyq / 2:.4g} "
                       f"Hz, the top half of the band of its {fs:.4g} samples/s (Nyquist {nyq:.4g} Hz): under-sampled "
                       "motion or noise, which the fitted derivatives follow; sample faster or give a cutoff (Hz)")
        elif limit < upper and frac[1, j] > TOP_BAND_ENERGY and rms[1, j] > floor:
            out.append(f"{src}: {names[j]}: {100 * frac[1, j]:.3g} % of the signal's energy is between {limit:.4g} "
                       f"and {upper:.4g} Hz, above {NYQUIST_FRACTION:g} x the Nyquist frequency of the output rate "
                       f"{traj.rate:g} samples/s: raise the rate or give a lower cutoff (Hz)")
    for j in range(x.shape[1]):
        events, count = sample_jumps(t, x[:, j])
        if not events:
            continue
        tj, change, sigmas = events[0]
        shift = f" (output t = {tj - traj.t0:.6g} s)" if traj.t0 != 0 else ""
        line = (f"{src}: {names[j]}: the samples jump near t = {tj:.6g} s{shift} ({names[j]} changes by {change:.3g} "
                f"between two samples; the fifth difference there is {sigmas:.3g} x its robust spread): the fitted "
                "fourth derivative, hence d2u and tau, jumps there")
        if len(events) > 1:
            line += "; also near " + ", ".join(f"t = {e[0]:.6g} s" for e in events[1:])
        if count > len(events):
            line += f" and {count - len(events)} more"
        out.append(line + "; remove the step or give a cutoff (Hz)")
    return out
