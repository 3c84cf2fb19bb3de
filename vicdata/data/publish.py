"""Putting a finished dataset in place without ever exposing a half-written one."""
from __future__ import annotations

import fcntl
import os
import shutil
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from vicdata import outputs
from vicdata.data.lerobot_v3 import NonFiniteData
from vicdata.errors import VicdataError


class OutputBusy(VicdataError):
    """Another run is writing the same output."""


@contextmanager
def writer_lock(out: str | Path, what: str) -> Iterator[None]:
    """Hold ``out`` for this run: a second run writing to the same output refuses in one line
    while this one lasts. The lock is the kernel's (``flock`` on ``.<name>.lock`` beside ``out``),
    so a run that is killed leaves nothing stuck; the file goes when the run ends."""
    out = Path(out)
    where = Path(os.path.abspath(out))
    path = where.parent / f".{where.name}.lock"
    while True:
        try:
            where.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise VicdataError(f"{out}: output directory is not writable ({exc.strerror or exc})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 200, 0).decode(errors="replace").strip() or "another run"
            os.close(fd)
            raise OutputBusy(f"{out}: {holder} is writing it now; wait for it to end (or stop it), "
                             "then run again") from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)                           # the file was removed under us: lock the new one
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"vicdata {what} (pid {os.getpid()})".encode(), 0)
        yield
    finally:
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass
        os.close(fd)


def staging_dir(out: Path) -> Path:
    """Where a dataset bound for ``out`` is built: a hidden sibling, ``.<name>.partial``."""
    out = Path(os.path.abspath(out))
    return out.parent / f".{out.name}.partial"


def publish(final: Path, out: Path, kind: str = "dataset") -> None:
    """Move the complete output ``final`` to ``out``, marked as vicdata's ``kind``
    (:func:`vicdata.outputs.replace`: only an output of that kind is replaced, never a partial one
    is seen)."""
    outputs.replace(Path(final), Path(os.path.abspath(out)), kind)


@contextmanager
def staged_dataset(out: Path, keep_staging: bool = False, kind: str = "dataset") -> Iterator[Path]:
    """Build an output bound for ``out`` (a dataset, or another ``kind``) and put it in place: the
    block writes it into the directory this yields (``<staging>/dataset``, not yet created); when
    the block ends it is published to ``out`` (:func:`publish`) and the staging directory is
    removed. If the block raises, nothing is published and the staging directory is removed, or with
    ``keep_staging`` (a run that ``--resume`` completes) stays as it is.

    Whatever an earlier run left is cleared first: the whole staging directory, or with
    ``keep_staging`` (it holds the run's own files, e.g. generate's finished episodes) only its
    ``dataset``."""
    out = Path(out)
    staging = staging_dir(out)
    final = staging / "dataset"
    stale = final if keep_staging else staging
    if stale.exists():
        shutil.rmtree(stale)
    try:
        yield final
    except NonFiniteData as exc:               # data that must not be published: no staging kept either
        shutil.rmtree(staging, ignore_errors=True)
        inner = exc.where is not None and exc.where.is_relative_to(final)
        raise NonFiniteData(exc.detail, out / exc.where.relative_to(final) if inner else exc.where or out) from None
    except BaseException:                      # only a resumable run (keep_staging) keeps what it staged
        if not keep_staging:
            shutil.rmtree(staging, ignore_errors=True)
        raise
    publish(final, out, kind)
    shutil.rmtree(staging, ignore_errors=True)
