"""Comparisons of generated files with what their generators build now, to 1e-12 relative in every
number and exactly in everything else: numpy's matrix products round differently on CPUs with
other SIMD extensions (numbers differ in the 16th digit between an AVX-512 and an AVX2 machine),
while a stale file differs by far more."""
from __future__ import annotations

import re

REL = 1e-12
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= REL * max(1.0, abs(a), abs(b))


def assert_same_structure(a, b, where: str = "") -> None:
    """Nested dicts / lists: the same keys, lengths and strings, numbers within REL."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            assert_same_structure(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_structure(x, y, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(a, (int, float)) and isinstance(b, (int, float)) and _close(a, b), (where, a, b)
    else:
        assert a == b, (where, a, b)


def assert_same_text(a: str, b: str) -> None:
    """Two texts equal outside their numbers, and number by number within REL."""
    assert _NUMBER.split(a) == _NUMBER.split(b), "the texts differ outside their numbers"
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    assert len(na) == len(nb)
    for i, (x, y) in enumerate(zip(na, nb)):
        assert _close(float(x), float(y)), (i, x, y)
