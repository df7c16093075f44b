"""Atomic writes: every file windcam writes appears complete or not at all.

One helper for the whole package: the data goes to a temporary file in the target's own
directory (so the final rename never crosses file systems), is flushed and fsync'ed, and
is renamed over the target; on any failure, including KeyboardInterrupt, the temporary
file is removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = ["IMAGE_FORMATS", "LOCK_NAME", "atomic_path", "check_image_path", "check_out_file", "check_out_folder",
           "commit_temp", "folder_lock", "json_safe",
           "owned_folder", "pyplot", "save_figure_atomic", "target_of_temp", "temp_path_for",
           "write_bytes_atomic", "write_json_atomic", "write_text_atomic"]

#: Every temporary file windcam makes ends with this (after the real suffix's stem).
TEMP_MARK = ".windcam-tmp"


#: File types windcam writes plots and previews as (matplotlib's raster and vector formats).
IMAGE_FORMATS = ("png", "jpg", "jpeg", "pdf", "svg")


def check_out_folder(path: str | Path, *, what: str = "output") -> Path:
    """``path`` as an output folder, checked before any work: not a file, not under a file,
    and creatable or writable (:class:`~windcam.errors.ConfigError` naming it otherwise)."""
    from windcam.errors import ConfigError

    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{path}: is a file, not a folder; choose another {what} folder (out)", settings=("out",))
    _check_writable_under(path, path, f"{what} folder")
    return path


def check_out_file(path: str | Path, *, what: str = "output") -> Path:
    """``path`` as an output file, checked before any work: not a folder, its folder
    creatable or writable (a ConfigError naming it otherwise)."""
    from windcam.errors import ConfigError

    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder; give a file name for the {what} (out)", settings=("out",))
    _check_writable_under(path, path.parent, f"{what} file")
    if path.exists() and not os.access(path, os.W_OK):
        raise ConfigError(f"{path}: is not writable; choose another {what} file (out)", settings=("out",))
    return path


def _check_writable_under(path: Path, folder: Path, what: str) -> None:
    """``folder`` (``path``'s, to create if absent) lies under a writable folder, not a file."""
    from windcam.errors import ConfigError

    parent = folder
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(f"{path}: {parent} is a file, so no folder can be made under it; choose another {what} "
                          "(out)", settings=("out",))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"{path}: {parent} is not writable; choose another {what} (out)", settings=("out",))


#: The lock file of a folder a run is writing into (:func:`owned_folder`).
LOCK_NAME = ".windcam.lock"


def _lock(folder: Path, command: str) -> int:
    """An exclusive ``flock`` on ``folder/.windcam.lock`` (released by the kernel when the
    process dies, so a crash leaves no stale lock); a ConfigError when another run holds it."""
    import fcntl

    from windcam.errors import ConfigError

    path = folder / LOCK_NAME
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 200).decode(errors="replace").strip() or "another process"
            os.close(fd)
            raise ConfigError(f"{folder}: another windcam run ({holder}) is writing into it; wait for it to end or "
                              "choose another folder (out)", settings=("out",)) from None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a lock file its last owner removed while we opened it
            os.ftruncate(fd, 0)
            os.write(fd, f"windcam {command}, pid {os.getpid()}".encode())
            return fd
        os.close(fd)


@contextlib.contextmanager
def folder_lock(folder: str | Path, command: str) -> Iterator[Path]:
    """Hold ``folder``'s lock (:func:`owned_folder`'s) while a long-running command appends to
    it (``windcam watch``): a second run into it is refused; nothing is staged."""
    folder = Path(folder)
    fd = _lock(folder, command)
    try:
        yield folder
    finally:
        (folder / LOCK_NAME).unlink(missing_ok=True)
        os.close(fd)


@contextlib.contextmanager
def owned_folder(folder: str | Path, *, outputs: tuple[str, ...], overwrite: bool = False, command: str,
                 what: str = "output") -> Iterator[Path]:
    """Own ``folder`` for one run and yield a hidden staging folder inside it to write to.

    - A lock refuses a second concurrent run into ``folder`` (one line, ConfigError).
    - A folder that holds any of ``outputs`` (an earlier run's) is refused unless
      ``overwrite``; then those outputs are replaced whole, so none of the earlier run's
      files stays beside the new ones.
    - Everything the run wrote into the staging folder is renamed into ``folder`` at the
      end; a failed or interrupted run leaves ``folder`` as it was (and removes it when the
      run created it).
    """
    from windcam.errors import ConfigError

    folder = check_out_folder(folder, what=what)
    created = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    fd = None
    stage = folder / f".stage.{secrets.token_hex(4)}{TEMP_MARK}"
    try:
        fd = _lock(folder, command)
        earlier = [name for name in outputs if (folder / name).exists()]
        if earlier and not overwrite:
            raise ConfigError(f"{folder}: holds an earlier {command} run ({', '.join(earlier[:4])}); choose another "
                              "folder, or replace that run whole (overwrite)", settings=("overwrite",))
        stage.mkdir()
        yield stage
        for name in outputs:  # the earlier run goes whole, even the files this run does not write
            old = folder / name
            if old.is_dir() and not old.is_symlink():
                import shutil

                shutil.rmtree(old)
            else:
                old.unlink(missing_ok=True)
        for item in sorted(stage.iterdir()):
            os.replace(item, folder / item.name)
        stage.rmdir()
        _fsync_dir(folder)
    except BaseException:
        import shutil

        shutil.rmtree(stage, ignore_errors=True)
        if created and fd is not None:
            (folder / LOCK_NAME).unlink(missing_ok=True)
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when nothing else appeared in it
        raise
    finally:
        if fd is not None:
            (folder / LOCK_NAME).unlink(missing_ok=True)
            os.close(fd)


def check_image_path(path: str | Path, *, what: str = "plot") -> Path:
    """``path`` if its suffix names an image format windcam writes, else a ConfigError."""
    from windcam.errors import ConfigError

    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in IMAGE_FORMATS:
        kind = f"{suffix!r}" if suffix else "a file without a suffix"
        raise ConfigError(f"{path}: cannot write a {what} as {kind}; name it ." + ", .".join(IMAGE_FORMATS))
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder; give a file name for the {what}")
    return path


def temp_path_for(path: str | Path) -> Path:
    """A fresh hidden temporary name beside ``path`` that keeps its suffix (for tools that
    infer the format from it): ``dir/.<stem>.<random>.windcam-tmp<suffix>``."""
    path = Path(path)
    return path.with_name(f".{path.stem}.{secrets.token_hex(4)}{TEMP_MARK}{path.suffix}")


def target_of_temp(path: str | Path) -> Path:
    """The file a temporary name of :func:`temp_path_for` stands for (any other path as it is):
    what a message shows a user."""
    path = Path(path)
    stem, mark, suffix = path.name.partition(TEMP_MARK)
    head, _, token = stem.rpartition(".")
    if not mark or not head.startswith(".") or len(token) != 8:
        return path
    return path.with_name(head[1:] + suffix)


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system allows it
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def commit_temp(tmp: str | Path, path: str | Path, *, fsync: bool = True) -> Path:
    """fsync ``tmp`` (unless ``fsync=False``) and rename it over ``path`` (same directory)."""
    tmp, path = Path(tmp), Path(path)
    if fsync:
        _fsync_file(tmp)
    os.replace(tmp, path)
    if fsync:
        _fsync_dir(path.parent)
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, *, fsync: bool = True) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to; commit it on success.

    ``fsync=False`` keeps the all-or-nothing rename but skips the flush to disk: for
    intermediate files that a crash makes the program recompute anyway (the dataset
    build's per-video clips, whose ``result.json`` marker is fsync'ed).

    Examples
    --------
    >>> with atomic_path(out / "clip.npy") as tmp:   # doctest: +SKIP
    ...     np.save(tmp, array)
    """
    path = Path(path)
    tmp = temp_path_for(path)
    try:
        yield tmp
        commit_temp(tmp, path, fsync=fsync)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text_atomic(path: str | Path, text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (no newline translation)."""
    return write_bytes_atomic(path, text.encode(encoding))


def json_safe(obj: object) -> object:
    """``obj`` with every non-finite float (NaN: no estimate) as None, nested in dicts and
    lists, so its JSON is standard (``null``)."""
    import math

    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    return obj


def write_json_atomic(path: str | Path, obj: object) -> Path:
    """Write ``obj`` as indented, key-sorted JSON (deterministic bytes) atomically."""
    return write_text_atomic(path, json.dumps(obj, indent=2, sort_keys=True) + "\n")


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the headless Agg backend (every figure windcam writes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure_atomic(fig: object, path: str | Path) -> Path:
    """Save a matplotlib figure to ``path`` (format from its suffix) atomically, then close it."""
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=path.suffix.lstrip(".").lower() or "png")  # type: ignore[attr-defined]
    finally:
        plt.close(fig)  # type: ignore[arg-type]
    return path
