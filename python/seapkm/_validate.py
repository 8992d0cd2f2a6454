"""Input checks shared by the Python API: every error names the field path."""

from __future__ import annotations

import numbers

import numpy as np


def fail(where: str, what: str):
    raise ValueError(f"{where}: {what}")


def check_finite(a: np.ndarray, where: str) -> None:
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        fail(where, f"non-finite value at index {tuple(int(i) for i in bad)}")


def _short(value) -> str:
    """repr of a value for an error message, cut to 60 characters."""
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."


def as_vector(value, n: int, where: str, allow_inf: bool = False) -> np.ndarray:
    """A length-n float vector, or a ValueError naming `where`."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        fail(where, f"expected {n} numbers")
    try:
        items = list(value)
    except TypeError:
        fail(where, f"expected {n} numbers")
    if len(items) != n:
        fail(where, f"expected {n} numbers, got {len(items)}")
    for item in items:
        if isinstance(item, bool) or not isinstance(item, (numbers.Real, np.floating, np.integer)):
            fail(where, f"expected {n} numbers, got {_short(item)}")
    try:
        a = np.asarray(items, dtype=float)
    except OverflowError:
        fail(where, "a number too large for a double")
    if allow_inf:
        if np.any(np.isnan(a)):
            fail(where, "NaN value")
    else:
        check_finite(a, where)
    return a


def as_matrix3(value, where: str) -> np.ndarray:
    """A 3x3 float matrix from nested lists, or a ValueError naming `where`."""
    try:
        rows = list(value)
    except TypeError:
        fail(where, "expected a 3x3 matrix (3 rows of 3 numbers)")
    if len(rows) != 3:
        fail(where, f"expected a 3x3 matrix (3 rows of 3 numbers), got {len(rows)} rows")
    return np.array([as_vector(r, 3, f"{where}[{i}]") for i, r in enumerate(rows)])


def as_number(value, where: str, positive: bool = False, nonnegative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        fail(where, f"expected a number, got {_short(value)}")
    try:
        x = float(value)
    except OverflowError:
        fail(where, "a number too large for a double")
    if not np.isfinite(x):
        fail(where, "not finite")
    if positive and not x > 0:
        fail(where, f"must be positive, got {x}")
    if nonnegative and not x >= 0:
        fail(where, f"must be non-negative, got {x}")
    return x


def yaml_error_line(e) -> str:
    """PyYAML's multi-line message as one line with the position."""
    mark = getattr(e, "problem_mark", None)
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    if mark is not None:
        return f"malformed YAML at line {mark.line + 1}, column {mark.column + 1}: {problem}"
    return f"malformed YAML: {problem}"


TASK_NAMES = ("x", "y", "z", "a", "b", "c")


def task_names(value, where: str) -> list[str]:
    """Task coordinate names: a non-empty, ordered subset of x y z a b c."""
    if not isinstance(value, list) or not value:
        fail(where, "expected a list of task coordinates, an ordered subset of [x, y, z, a, b, c]")
    for name in value:
        if not isinstance(name, str) or name not in TASK_NAMES:
            fail(where, f"unknown task coordinate {_short(name)} (allowed: x, y, z, a, b, c)")
    idx = [TASK_NAMES.index(n) for n in value]
    if len(set(idx)) != len(idx) or idx != sorted(idx):
        fail(where, f"task coordinates must be distinct and in the order x, y, z, a, b, c, got {value}")
    return list(value)
