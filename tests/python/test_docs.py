"""The tutorial's code blocks run, in order, and what it quotes and shows exists.

The blocks run from an empty folder that sees the repository's examples/ (a symlink), so a block
that writes into a folder it did not create fails here as it would for a reader.
"""

import os
import re
import shlex
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TUTORIAL = os.path.join(ROOT, "docs", "tutorial.md")


def _text() -> str:
    return open(TUTORIAL, encoding="utf-8").read()


def _blocks(text: str) -> list[tuple[str, str]]:
    """(language, code) of every fenced block, in document order."""
    return re.findall(r"```(\w+)\n(.*?)```", text, flags=re.S)


def _seapkm() -> list[str]:
    exe = os.path.join(os.path.dirname(sys.executable), "seapkm")
    if os.path.exists(exe):
        return [exe]
    found = shutil.which("seapkm")
    if found is None:
        pytest.skip("the seapkm command is not installed next to this Python")
    return [found]


def _commands(block: str) -> list[list[str]]:
    """The commands of a sh block: one per line, backslash continuations joined, comments dropped."""
    joined = block.replace("\\\n", " ")
    out = []
    for line in joined.splitlines():
        words = shlex.split(line, comments=True)
        if words:
            out.append(words)
    return out


@pytest.fixture
def reader_folder(tmp_path, monkeypatch):
    os.symlink(os.path.join(ROOT, "examples"), tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_tutorial_blocks_run_in_order_from_an_empty_folder(reader_folder):
    blocks = _blocks(_text())
    python = [code for lang, code in blocks if lang == "python"]
    shell = [code for lang, code in blocks if lang == "sh"]
    assert len(python) >= 7 and len(shell) >= 6
    namespace = {}
    seapkm_cmd = _seapkm()
    for lang, code in blocks:
        if lang == "python":
            exec(compile(code, "docs/tutorial.md", "exec"), namespace)
        elif lang == "sh":
            for words in _commands(code):
                assert words[0] == "seapkm", f"the tutorial runs only seapkm commands, got {words}"
                run = subprocess.run(seapkm_cmd + words[1:], capture_output=True, text=True, timeout=300)
                assert run.returncode == 0, f"{' '.join(words)} failed:\n{run.stdout}\n{run.stderr}"
    # what the blocks claim
    res = namespace["res"]
    assert res.u.shape == (len(res.t), 6)
    assert namespace["res_rrr"].u.shape == (len(namespace["res_rrr"].t), 3)
    assert namespace["res_4"].u.shape == (len(namespace["res_4"].t), 4)
    assert namespace["five_bar"].massless_free_directions.shape == (1, 6)
    for folder in ("out/my_run", "out/torso", "out/planar_3rrr", "out/five_bar", "out/delta", "out/planar_4rrr"):
        assert (reader_folder / folder / "results.csv").is_file(), folder
    assert (reader_folder / "out/planar_3rrr/report.html").is_file()


def test_tutorial_yaml_excerpts_are_in_the_files_they_name():
    excerpts = [code for lang, code in _blocks(_text()) if lang == "yaml"]
    assert len(excerpts) >= 5
    for code in excerpts:
        first, _, body = code.partition("\n")
        assert first.startswith("# examples/models/"), f"an excerpt names its file first: {first!r}"
        source = open(os.path.join(ROOT, first[2:].strip()), encoding="utf-8").read()
        for chunk in re.split(r"^# \.\.\.\n", body, flags=re.M):
            assert chunk.strip() and chunk in source, f"not in {first[2:]}:\n{chunk}"


def test_tutorial_pictures_exist():
    images = re.findall(r"!\[[^\]]*\]\((images/[^)]+)\)", _text())
    assert len(images) >= 5
    for image in images:
        assert os.path.isfile(os.path.join(ROOT, "docs", image)), image
