"""Output files are written whole or not at all: write to a temporary file, flush it to disk,
then rename. A folder of outputs that belong together (results.csv and model.yaml) gets a
manifest written last, with the SHA-256 of each file: a reader then knows the files are one set,
even after a kill between two renames (docs/formats.md, "Other outputs")."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import time

MANIFEST = "manifest.json"


def atomic_write_text(path: str, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: str, data: bytes) -> None:
    with atomic_writer(path, "wb") as f:
        f.write(data)


@contextlib.contextmanager
def atomic_writer(path: str, mode: str = "w"):
    """A file opened for writing under a temporary name beside path: on a clean exit it is
    flushed to disk and renamed to path (with an ordinary new file's permissions); on an error
    it is removed and path is untouched."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=directory)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())  # the data is on disk before the name points to it
        # mkstemp makes the file private (0600); give it the permissions of an ordinary new file
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
        _fsync_dir(directory)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _fsync_dir(directory: str) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def clean_stale_temporaries(folder: str, older_than_s: float = 3600.0) -> None:
    """Remove .tmp-* files an interrupted writer left in folder (older than an hour: not a writer
    running now)."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    now = time.time()
    for name in names:
        if name.startswith(".tmp-"):
            path = os.path.join(folder, name)
            try:
                if now - os.stat(path).st_mtime > older_than_s:
                    os.unlink(path)
            except OSError:
                pass


def write_manifest(folder: str, names: list[str]) -> None:
    """folder/manifest.json with the SHA-256 of each named file: written after them, atomically."""
    files = {name: _sha256(os.path.join(folder, name)) for name in names}
    atomic_write_text(os.path.join(folder, MANIFEST), json.dumps({"seapkm": 1, "files": files}, indent=1) + "\n")


def check_manifest(folder: str, names: list[str]) -> str | None:
    """None if folder's manifest lists these files with their current contents (or there is no
    manifest: an output of an older version), else a one-line reason."""
    path = os.path.join(folder, MANIFEST)
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            files = json.load(f)["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return f"{path} is unreadable"
    for name in names:
        if name not in files:
            return f"{name} is not listed in {path}"
        if not os.path.isfile(os.path.join(folder, name)) or _sha256(os.path.join(folder, name)) != files[name]:
            return (f"{name} is not the file {MANIFEST} was written with: the folder mixes outputs of two runs "
                    f"(an interrupted or concurrent write?); solve again")
    return None


def write_actuator_table(model, path: str) -> None:
    """actuators.csv beside results.csv: which limb and joint actuator i (the suffix of u_i, tau_i
    ...) is, its joint type and units."""
    lines = ["actuator,name,limb,joint,type,coordinate_unit,force_unit"]
    for i, ((l, k), name) in enumerate(zip(model.actuators, model.actuator_names)):
        kind = model.joint_types[l][k]
        units = ("m", "N") if kind == "prismatic" else ("rad", "N m")
        lines.append(f"{i + 1},{name},{model.limb_names[l]},{k},{kind},{units[0]},{units[1]}")
    atomic_write_text(path, "\n".join(lines) + "\n")
