"""The tutorial's Python blocks run, in order, and their assertions hold."""

import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_tutorial_python_blocks_run(tmp_path, monkeypatch):
    text = open(os.path.join(ROOT, "docs", "tutorial.md"), encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 4
    monkeypatch.chdir(ROOT)
    os.makedirs(os.path.join(ROOT, "out", "tutorial"), exist_ok=True)
    namespace = {}
    for block in blocks:
        exec(compile(block, "docs/tutorial.md", "exec"), namespace)
    assert namespace["res"].u.shape == (len(namespace["res"].t), 6)
