"""Pareto front of `seapkm design` (seapkm.design_analysis.pareto_mask) against the definition,
checked by brute force on random integer objectives (many ties) with 1 to 4 objectives. < 1 s."""

import numpy as np
import pytest

from seapkm.design_analysis import pareto_mask


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_pareto_mask_is_the_set_of_non_dominated_points(k):
    rng = np.random.default_rng(k)
    for n in (1, 2, 7, 300):
        F = rng.integers(0, 5, (n, k)).astype(float)
        dominated = np.array([np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1)) for f in F])
        assert np.array_equal(pareto_mask(F), ~dominated), (k, n)
    assert pareto_mask(np.zeros((0, k))).shape == (0,)
