"""YAML reading for model, trajectory and study files: PyYAML's safe loader with YAML 1.2 floats.

PyYAML follows YAML 1.1, where ``1e-5`` and ``2E+3`` (no decimal point) are strings; YAML 1.2 and
every other tool read them as numbers, so the resolver here does too.
"""

from __future__ import annotations

import re

import yaml

__all__ = ["load"]


class _Loader(yaml.SafeLoader):
    pass


# the YAML 1.2 core-schema float, plus PyYAML's own forms (.inf, .nan, 1_000.5)
_FLOAT = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_Loader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
for _first in list("-+0123456789."):
    _Loader.yaml_implicit_resolvers[_first] = [
        (tag, regexp) for tag, regexp in _Loader.yaml_implicit_resolvers.get(_first, [])
        if tag != "tag:yaml.org,2002:float"
    ]
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))


def load(text: str):
    """Parse one YAML document with the safe loader and YAML 1.2 floats."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
