"""Atheris (libFuzzer for Python) harnesses of seapkm's loaders (docs/reliability.md, "Fuzzing"):

    python tests/fuzz/atheris_harness.py TARGET [libFuzzer options] CORPUS_DIR...

TARGET is one of
  model_yaml       seapkm.load_model on the bytes as a model file          may raise ModelError
  trajectory_yaml  seapkm.load_trajectory on the bytes as a trajectory file  may raise TrajectoryError
                   (in a folder holding samples.csv and torso_mocap.csv, which a samples trajectory may name), then
                   evaluated at 8 times
  samples_csv      a samples trajectory whose CSV file is the bytes        may raise TrajectoryError
  text_model       the C++ text model reader and the model's validation, through the binding
                   (seapkm._core._read_model_text)                         may raise RuntimeError
                                                                           (reader) or ValueError
                                                                           (validation)
  text_samples     the C++ task-sample reader, through the binding         may raise RuntimeError

Any other exception, a hang (-timeout) or a crash is a finding: libFuzzer writes the input to
crash-*/timeout-* and exits non-zero. The Python modules of seapkm and PyYAML are instrumented
(coverage-guided); the C++ extension is not (the clang build of tests/fuzz is for that).
"""

from __future__ import annotations

import os
import sys
import tempfile
import warnings

import atheris

with atheris.instrument_imports(include=["seapkm", "yaml"]):
    import seapkm
    import seapkm.samples_trajectory  # noqa: F401
    from seapkm import _core

# scratch folder of the fuzzed files (libFuzzer exits without Python's cleanup: give one to reuse)
WORK = os.environ.get("SEAPKM_FUZZ_WORK") or tempfile.mkdtemp(prefix="seapkm-fuzz-")
os.makedirs(WORK, exist_ok=True)
SEED_CSV = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "examples", "trajectories", "torso_mocap.csv")


def _write(name: str, data: bytes) -> str:
    path = os.path.join(WORK, name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def _one_line(e: BaseException) -> None:
    msg = str(e)
    if not msg or "\n" in msg:
        raise AssertionError(f"{type(e).__name__} message is not one line: {msg!r}")


def model_yaml(data: bytes) -> None:
    path = _write("model.yaml", data)
    try:
        seapkm.load_model(path)
    except seapkm.ModelError as e:
        _one_line(e)


def trajectory_yaml(data: bytes) -> None:
    path = _write("trajectory.yaml", data)
    try:
        traj = seapkm.load_trajectory(path)
    except seapkm.TrajectoryError as e:
        _one_line(e)
        return
    import numpy as np

    x = traj.derivatives(np.linspace(0.0, traj.duration, 8))
    if x.shape != (8, 5, traj.dof):
        raise AssertionError(f"derivatives shape {x.shape}")


def samples_csv(data: bytes) -> None:
    _write("fuzzed.csv", data)
    try:
        seapkm.trajectory_from_dict({"seapkm": 1, "kind": "samples", "file": "fuzzed.csv", "rate": 100}, WORK)
    except seapkm.TrajectoryError as e:
        _one_line(e)


# The C++ extension gives atheris no coverage, so for the text readers a raw input would not be
# kept or grown: an input that is not itself a text file ("seapkm_...") instead picks one of the
# example files and edits its tokens (replace by an extreme value or a keyword, delete,
# duplicate), every choice taken from the input's bytes (deterministic for a given input).
TEXT_SEEDS: dict[str, list[list[bytes]]] = {}
EXTREMES = [b"0", b"-1", b"1", b"2", b"6", b"7", b"64", b"65", b"-0", b"1e308", b"-1e308", b"1e-320", b"nan", b"inf",
            b"-inf", b"2147483647", b"2147483648", b"-2147483649", b"1e300", b"0x10", b"1.5", b"#", b"\xff\xfe",
            b"joint", b"body", b"limb", b"revolute", b"prismatic", b"actuator", b"redundancy", b"minimum-norm", b"none"]


def _edited(kind: str, data: bytes) -> bytes:
    if data.startswith(b"seapkm_") or not TEXT_SEEDS.get(kind):
        return data
    fdp = atheris.FuzzedDataProvider(data)
    seeds = TEXT_SEEDS[kind]
    tokens = list(seeds[fdp.ConsumeIntInRange(0, len(seeds) - 1)])
    for _ in range(fdp.ConsumeIntInRange(1, 6)):
        if not tokens:
            break
        op, k = fdp.ConsumeIntInRange(0, 4), fdp.ConsumeIntInRange(0, len(tokens) - 1)
        if op == 0:
            tokens[k] = EXTREMES[fdp.ConsumeIntInRange(0, len(EXTREMES) - 1)]
        elif op == 1:
            del tokens[k]
        elif op == 2:
            tokens.insert(k, tokens[k])
        elif op == 3:
            tokens[k] = repr(fdp.ConsumeRegularFloat() if fdp.ConsumeBool() else fdp.ConsumeFloat()).encode()
        else:
            del tokens[k:]
    return b" ".join(tokens)


def text_model(data: bytes) -> None:
    try:
        _core._read_model_text(_edited("text_model", data), "fuzz")
    except (RuntimeError, ValueError) as e:
        if type(e) not in (RuntimeError, ValueError):
            raise
        _one_line(e)


def text_samples(data: bytes) -> None:
    try:
        t, x = _core._read_task_samples_text(_edited("text_samples", data), "fuzz")
    except RuntimeError as e:
        if type(e) is not RuntimeError:
            raise
        _one_line(e)
        return
    if x.shape[:2] != (t.size, 5):
        raise AssertionError(f"samples shapes {t.shape} {x.shape}")


TARGETS = {f.__name__: f for f in (model_yaml, trajectory_yaml, samples_csv, text_model, text_samples)}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(__doc__)
    target = TARGETS[sys.argv[1]]
    if target in (text_model, text_samples):  # the example files, as token lists (see _edited)
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import make_seeds

        seeds = os.path.join(WORK, "seeds")
        make_seeds.main(seeds)
        for kind in ("text_model", "text_samples"):
            folder = os.path.join(seeds, kind)
            TEXT_SEEDS[kind] = [open(os.path.join(folder, f), "rb").read().split() for f in sorted(os.listdir(folder))]
    with open(SEED_CSV, "rb") as f:  # the file a fuzzed samples trajectory may name
        head = b"".join(f.readlines()[:41])
    _write("samples.csv", head)
    _write("torso_mocap.csv", head)

    def test_one_input(data: bytes) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            target(data)

    atheris.Setup([sys.argv[0]] + sys.argv[2:], test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
