"""Output files are written whole or not at all: write to a temporary file, flush it to disk,
then rename. A folder of outputs that belong together (results.csv and model.yaml) gets a
manifest written last, with the SHA-256 of each file: a reader then knows the files are one set.
A whole results folder is written under a temporary name beside it and swapped into place in one
step (output_folder), so a kill at any point leaves the old complete folder or the new one
(docs/reliability.md, "Outputs"; docs/formats.md, "Other outputs").

Temporary names start with ".tmp-<pid>-" (the writer's process id): the next run removes those of
writers no longer running."""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import re
import shutil
import sys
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
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{os.getpid()}-", dir=directory)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())  # the data is on disk before the name points to it
        # mkstemp makes the file private (0600); give it the permissions of an ordinary new file
        os.chmod(tmp, 0o666 & ~_umask())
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


def _writer_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. another user's process: alive
        return True
    return True


_TMP = re.compile(r"^\.tmp-(\d+)-")


def _is_stale(path: str, name: str, older_than_s: float) -> bool:
    m = _TMP.match(name)
    if m:  # ours: stale once its writer has gone
        return not _writer_alive(int(m.group(1)))
    try:  # an older version's name (.tmp-XXXX): by age
        return time.time() - os.lstat(path).st_mtime > older_than_s
    except OSError:
        return False


def _remove(path: str) -> None:
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        else:
            os.unlink(path)
    except OSError:
        pass


def clean_stale_temporaries(folder: str, older_than_s: float = 3600.0) -> None:
    """Remove the .tmp-* files an interrupted writer left in folder: those named with the id of a
    process no longer running, and unnamed ones older than an hour."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        path = os.path.join(folder, name)
        if name.startswith(".tmp-") and _is_stale(path, name, older_than_s):
            _remove(path)


def _exchange(a: str, b: str) -> bool:
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    if fn(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), b)


def _leftovers(parent: str, base: str):
    """(name, pid, is_old) of the staging folders for parent/base left by earlier writers."""
    pattern = re.compile(r"^\.tmp-(\d+)-[A-Za-z0-9_]{8}-(old-)?" + re.escape(base) + "$")
    try:
        names = os.listdir(parent)
    except OSError:
        return []
    return [(n, int(m.group(1)), bool(m.group(2))) for n in names if (m := pattern.match(n))]


def _recover(parent: str, base: str) -> None:
    """Remove the staging folders of writers that are gone; if one died between moving the old
    folder aside and the new one in (only without renameat2), put the old one back first."""
    target = os.path.join(parent, base)
    for name, pid, is_old in sorted(_leftovers(parent, base), key=lambda e: not e[2]):
        if _writer_alive(pid):
            continue
        path = os.path.join(parent, name)
        if is_old and not os.path.lexists(target):
            try:
                os.rename(path, target)
                continue
            except OSError:
                pass
        _remove(path)


def _carry_over(old: str, new: str, skip: set[str]) -> None:
    """Hard-link (or copy) into new every entry of old that new lacks and skip does not name, so
    files the user keeps in a results folder survive the swap (old is left intact)."""
    try:
        names = os.listdir(old)
    except OSError:
        return
    for name in names:
        if name in skip or name.startswith(".tmp-") or os.path.lexists(os.path.join(new, name)):
            continue
        src, dst = os.path.join(old, name), os.path.join(new, name)
        if os.path.islink(src):
            os.symlink(os.readlink(src), dst)
        elif os.path.isdir(src):
            shutil.copytree(src, dst, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(src, dst)


def _link_or_copy(src: str, dst: str) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _in_place(target: str) -> bool:
    """Folders that cannot be swapped: symbolic links, mount points, the working folder or one
    holding it (the shell would be left in a removed folder)."""
    if os.path.islink(target) or (os.path.isdir(target) and os.path.ismount(target)):
        return True
    try:
        cwd = os.path.realpath(os.getcwd())
    except OSError:
        return False
    real = os.path.realpath(target)
    return cwd == real or cwd.startswith(real.rstrip(os.sep) + os.sep)


@contextlib.contextmanager
def output_folder(path: str, outputs=()):
    """A results folder written whole: yields a fresh folder beside path (parent/.tmp-<pid>-...)
    to write every output into; on a clean exit the entries of an existing folder at path that
    are not outputs (names in outputs) nor written anew are linked into it, it is flushed to disk
    and swapped with path in one step (renameat2 RENAME_EXCHANGE; elsewhere two renames, and the
    next run puts the old folder back if a kill fell between them), then the old folder is
    removed. On an error the new folder is removed and path is untouched. Where a folder cannot be
    swapped (a symbolic link, a mount point, the working folder) the outputs are written in place,
    the old manifest removed first and the new one written last. OSError when path's parent cannot
    be created or written."""
    target = os.path.abspath(os.fspath(path))
    parent, base = os.path.dirname(target), os.path.basename(target)
    os.makedirs(parent, exist_ok=True)
    _recover(parent, base)
    if os.path.isdir(target):
        clean_stale_temporaries(target)
    if _in_place(target) or not os.access(parent, os.W_OK):
        os.makedirs(target, exist_ok=True)
        try:
            os.unlink(os.path.join(target, MANIFEST))  # the old set is no longer one
        except FileNotFoundError:
            pass
        yield target
        return
    if os.path.lexists(target) and not os.path.isdir(target):
        raise FileExistsError(errno.EEXIST, "exists and is not a folder", target)
    stage = tempfile.mkdtemp(prefix=f".tmp-{os.getpid()}-", suffix=f"-{base}", dir=parent)
    old = None
    try:
        mode = os.stat(target).st_mode & 0o7777 if os.path.isdir(target) else 0o777 & ~_umask()
        os.chmod(stage, mode)
        yield stage
        if os.path.isdir(target):
            _carry_over(target, stage, set(outputs) | {MANIFEST})
        _fsync_dir(stage)
        if not os.path.lexists(target):
            os.rename(stage, target)
        elif _exchange(stage, target):
            old = stage
        else:
            old = stage[:-len(base)] + "old-" + base
            os.rename(target, old)
            try:
                os.rename(stage, target)
            except BaseException:
                os.rename(old, target)
                old = None
                raise
        _fsync_dir(parent)
    except BaseException:
        _remove(stage)
        raise
    if old is not None:
        _remove(old)


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def write_manifest(folder: str, names: list[str], digests: dict | None = None) -> None:
    """folder/manifest.json with the SHA-256 of each named file: written after them, atomically.
    digests: hex SHA-256 already computed by the writer of a file (from the very bytes it wrote,
    as the streamed results.csv does), so a large file is not read back."""
    digests = digests or {}
    files = {name: digests[name] if digests.get(name) else _sha256(os.path.join(folder, name)) for name in names}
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
