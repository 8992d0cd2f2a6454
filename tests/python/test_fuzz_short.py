"""Short, bounded, deterministic runs of the atheris fuzz harnesses (tests/fuzz/atheris_harness.py;
docs/reliability.md, "Fuzzing"): every loader and the C++ text readers (through the binding) get a
fixed number of inputs with a fixed seed, mutated from the examples (tests/fuzz/make_seeds.py).
A finding (an exception other than the loader's own error, a hang, a crash) fails the test with
the harness's report; `make fuzz` runs the same harnesses for minutes."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytest.importorskip("atheris")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HARNESS = os.path.join(ROOT, "tests", "fuzz", "atheris_harness.py")
# inputs per harness: a few seconds each on an idle machine
# seconds one input may take before it counts as a hang (longer under the sanitizers: make test-sanitize)
TIMEOUT = int(os.environ.get("SEAPKM_FUZZ_TIMEOUT", "20"))
RUNS = {"model_yaml": 200, "trajectory_yaml": 400, "samples_csv": 200, "text_model": 3000, "text_samples": 3000}


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    out = tmp_path_factory.mktemp("seeds")
    subprocess.run([sys.executable, os.path.join(ROOT, "tests", "fuzz", "make_seeds.py"), str(out)], check=True)
    return out


@pytest.mark.parametrize("target", list(RUNS))
def test_short_fuzz_run_finds_nothing(seeds, tmp_path, target):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    seed_dir = seeds / target
    assert any(seed_dir.iterdir()), f"no seeds for {target}"
    env = dict(os.environ, SEAPKM_FUZZ_WORK=str(tmp_path / "work"))
    cmd = [sys.executable, HARNESS, target, "-seed=1", f"-runs={RUNS[target]}", f"-timeout={TIMEOUT}", "-rss_limit_mb=2048",
           "-max_len=16384", f"-artifact_prefix={tmp_path}/", str(corpus), str(seed_dir)]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    report = p.stderr[-4000:]
    assert p.returncode == 0, f"{target}: fuzz finding (exit {p.returncode}):\n{report}"
    assert f"Done {RUNS[target]} runs" in p.stderr, report
    assert not [f for f in os.listdir(tmp_path) if f.startswith(("crash-", "timeout-", "oom-"))]


def test_text_reader_errors_through_the_binding_are_one_ascii_line():
    """The first finding of the text_model harness: a token of non-UTF-8 bytes was copied into the
    reader's message, which became a UnicodeDecodeError in Python instead of the RuntimeError."""
    from seapkm import _core

    for text, fragment in [(b"\x85", "got '\\x85'"), (b"seapkm_model 2 gravity 0 0 \xff" + b"9" * 500, "got '\\xff999"),
                           (b"seapkm_task_samples 2 2000000000 3", "unexpected end of file")]:
        with pytest.raises(RuntimeError) as info:
            (_core._read_task_samples_text if b"samples" in text else _core._read_model_text)(text, "f.txt")
        msg = str(info.value)
        assert msg.startswith("f.txt: token ") and fragment in msg and msg.isascii() and len(msg) < 160, msg
