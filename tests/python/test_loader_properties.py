"""Property-based tests of the loaders (hypothesis, derandomised so a run is reproducible): any
structure in any field of a model or trajectory gives a loaded object or a ModelError /
TrajectoryError with a one-line message, never another exception."""

from __future__ import annotations

import copy
import os

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import seapkm  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE = seapkm.load_model(os.path.join(ROOT, "examples", "models", "planar_3rrr.yaml")).spec

# hostile values: numbers of every size, strings, nested containers, booleans, None
leaves = st.one_of(st.none(), st.booleans(), st.integers(min_value=-10**30, max_value=10**30),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
values = st.recursive(leaves, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                      st.dictionaries(st.text(max_size=6), inner, max_size=4)),
                      max_leaves=12)

# paths into the model dict where a value is replaced
PATHS = [("name",), ("gravity",), ("platform",), ("platform", "task"), ("platform", "mass"), ("platform", "com"),
         ("platform", "inertia"), ("platform", "rpy"), ("platform", "position"), ("limbs",), ("limbs", 0),
         ("limbs", 0, "joints"), ("limbs", 0, "joints", 1), ("limbs", 0, "joints", 1, "axis"),
         ("limbs", 0, "joints", 0, "actuated"), ("limbs", 1, "bodies", 0), ("limbs", 1, "bodies", 0, "inertia"),
         ("limbs", 2, "attach"), ("actuators",), ("actuators", "stiffness"), ("actuators", "motor_inertia"),
         ("actuators", "redundancy"), ("actuators", "weights")]

SETTINGS = settings(max_examples=int(os.environ.get("SEAPKM_HYPOTHESIS_EXAMPLES", "60")), derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _replace(spec, path, value):
    d = spec
    for key in path[:-1]:
        d = d[key]
    if isinstance(d, list) and path[-1] >= len(d):
        return
    d[path[-1]] = value


@SETTINGS
@given(path=st.sampled_from(PATHS), value=values)
def test_any_value_in_any_model_field_is_loaded_or_named(path, value):
    spec = copy.deepcopy(BASE)
    _replace(spec, path, value)
    try:
        seapkm.model_from_dict(spec)
    except seapkm.ModelError as e:
        assert "\n" not in str(e) and str(e)


TRAJ_KEYS = ["kind", "duration", "rate", "offset", "amplitude", "omega", "phase", "waypoints", "durations",
             "coordinates", "file", "smoothing", "description", "seapkm"]


@SETTINGS
@given(changes=st.dictionaries(st.sampled_from(TRAJ_KEYS), values, max_size=3),
       kind=st.sampled_from(["sinusoid", "point-to-point", "samples"]))
def test_any_trajectory_dict_is_loaded_or_named(changes, kind):
    d = {"seapkm": 1, "kind": kind, "duration": 1.0, "rate": 50, "amplitude": [0.01, 0.01, 0.1],
         "omega": [1, 2, 3], "waypoints": [[0, 0, 0], [0.01, 0, 0]], "durations": [1.0], "file": "none.csv"}
    d.update(changes)
    try:
        seapkm.trajectory_from_dict(d, base_dir=ROOT)
    except seapkm.TrajectoryError as e:
        assert "\n" not in str(e) and str(e)
