"""YAML reading for model, trajectory and study files: PyYAML's safe loader with YAML 1.2 floats,
and the limits that make hostile files fail fast with a clear error.

PyYAML follows YAML 1.1, where ``1e-5`` and ``2E+3`` (no decimal point) are strings; YAML 1.2 and
every other tool read them as numbers, so the resolver here does too.

Limits (docs/formats.md): a document of at most MAX_BYTES; nesting at most MAX_DEPTH levels;
aliases (``*name``) allowed only while the document they expand to has at most MAX_NODES values
and no alias refers to a node that contains it: an alias shares a node, and a few lines of them
(an "alias bomb") expand into billions of values when the model is copied, validated or written.
"""

from __future__ import annotations

import re

import yaml

__all__ = ["load"]


MAX_BYTES = 16 << 20  # 16 MiB: the largest shipped model is 10 kB
MAX_DEPTH = 32       # the model format nests 6 levels
MAX_NODES = 1_000_000


class _Loader(yaml.SafeLoader):
    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            return super().compose_node(parent, index)  # no recursion: a node composed before
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self):
        node = super().compose_document()
        _check_expansion(node)
        return node


def _check_expansion(root) -> None:
    """The number of values the node graph expands to (aliases counted at every use), memoised per
    node so the count itself is linear; a node reachable from itself is refused."""
    size: dict[int, int] = {}
    on_path: set[int] = set()

    def count(node) -> int:
        key = id(node)
        if key in size:
            return size[key]
        if key in on_path:
            raise yaml.composer.ComposerError(None, None, "a YAML alias refers to a node that contains it",
                                              node.start_mark)
        on_path.add(key)
        if isinstance(node, yaml.MappingNode):
            n = 1 + sum(count(k) + count(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n = 1 + sum(count(v) for v in node.value)
        else:
            n = 1
        on_path.discard(key)
        if n > MAX_NODES:
            raise yaml.composer.ComposerError(None, None, f"the document expands to more than {MAX_NODES} values "
                                              "(YAML aliases used many times over)", node.start_mark)
        size[key] = n
        return n

    if root is not None:
        count(root)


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
    """Parse one YAML document with the safe loader, YAML 1.2 floats and the limits above; raises
    yaml.YAMLError (with a position where there is one)."""
    if len(text) > MAX_BYTES:
        raise yaml.YAMLError(f"the file is larger than {MAX_BYTES >> 20} MiB")
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except (ValueError, OverflowError, TypeError) as e:
        # PyYAML's constructors raise these for scalars that match a tag but are not one (a date of
        # month 13, "0b_"): malformed YAML like any other, not an internal error
        raise yaml.YAMLError(f"a value that cannot be read as its YAML type ({type(e).__name__}: {e})") from None


def read_text(path: str, max_bytes: int = MAX_BYTES) -> str:
    """A YAML file's text: a regular file of at most max_bytes, UTF-8; raises ValueError (one line)."""
    import os
    import stat

    st = os.stat(path)  # OSError is the caller's (cannot read)
    if not stat.S_ISREG(st.st_mode):
        raise ValueError("not a regular file")
    if st.st_size > max_bytes:
        raise ValueError(f"larger than {max_bytes >> 20} MiB")
    with open(path, "rb") as f:
        raw = f.read(max_bytes + 1)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"not UTF-8 text (byte {e.start})") from None
