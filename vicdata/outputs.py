"""Outputs vicdata owns: what a command may write over, and what it must leave alone.

Every directory a command publishes (a dataset, a model, an export, a recording, an evaluation…)
holds a small marker, ``.vicdata-output.json``: the kind of output and the top-level entries
vicdata wrote there. The rules every writing command follows, checked before any work:

* an ``--out`` that does not exist, or is an empty directory, is written;
* an ``--out`` that holds an output of the same kind is replaced only with ``--overwrite``;
  without it nothing is deleted (the command refuses, or for a run that continues — a study,
  ``--resume`` — carries on in it);
* anything else — a folder without the marker, an output of another kind, a regular file where a
  directory is asked for — is refused in one line, and nothing is deleted;
* an ``--out`` that equals, contains or lies inside one of the command's inputs is refused, and
  so is the working directory or a folder above it (an output is moved into place whole).

Files a user adds at the top level of an output (a card's ``README.md``, notes) are not vicdata's:
when the output is replaced they are moved into the new one, never deleted.
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Iterable

from vicdata.errors import VicdataError
from vicdata.version import __version__

MARKER = ".vicdata-output.json"
"""The marker file at the top of every output directory vicdata writes."""

KINDS = ("dataset", "model", "export", "recording", "evaluation", "comparison", "replay", "rollout",
         "flight logs", "study")
"""The kinds of output; ``--overwrite`` replaces an output only with one of the same kind."""


class OutputError(VicdataError):
    """An output directory that must not be written (or replaced) as asked."""


def kind_of(path: str | Path) -> str | None:
    """The kind of the vicdata output at ``path``, or None if it is not one (no readable marker)."""
    data = _marker(Path(path))
    return data.get("kind") if data else None


def _marker(path: Path) -> dict | None:
    try:
        data = json.loads((path / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("kind") not in KINDS:
        return None
    files = data.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        data["files"] = None
    return data


def mark(directory: str | Path, kind: str, files: Iterable[str] | None = None) -> None:
    """Write the marker of a ``kind`` output into ``directory``; ``files``: the top-level entries
    vicdata wrote (default: every entry there now)."""
    if kind not in KINDS:
        raise ValueError(f"unknown output kind {kind!r}")
    directory = Path(directory)
    names = sorted(p.name for p in directory.iterdir() if p.name != MARKER) if files is None else sorted(set(files))
    tmp = directory / f"{MARKER}.tmp"
    tmp.write_text(json.dumps({"kind": kind, "written_by": f"vicdata {__version__}", "files": names}, indent=1))
    os.replace(tmp, directory / MARKER)


def _resolved(path: str | Path) -> Path:
    return Path(os.path.realpath(os.path.expanduser(str(path))))


def check_inputs(out: str | Path, inputs: Iterable[str | Path | None], option: str = "--out") -> None:
    """Refuse an ``out`` that equals, contains or lies inside one of ``inputs`` (paths that exist;
    names of catalogue entries and the like are skipped)."""
    target = _resolved(out)
    here = _resolved(os.getcwd())
    if here.is_relative_to(target):
        how = "is" if here == target else "contains"
        raise OutputError(f"{option} {out}: {how} the working directory, which an output replaces whole; name a "
                          f"new directory in it instead (e.g. {option} ./NAME)")
    for given in inputs:
        if given is None or str(given) == "" or not os.path.lexists(os.path.expanduser(str(given))):
            continue
        source = _resolved(given)
        if target == source:
            how = "is"
        elif source.is_relative_to(target):
            how = "contains"
        elif target.is_relative_to(source):
            how = "lies inside"
        else:
            continue
        raise OutputError(f"{option} {out}: {how} the input {given}; write the output somewhere else "
                          "(nothing was written)")


def claim(out: str | Path, kind: str, overwrite: bool = False, inputs: Iterable = (), option: str = "--out",
          continues: bool = False) -> bool:
    """Check, before any work, that a command writing a ``kind`` output may write ``out``; returns
    whether ``out`` holds such an output now (one to replace, or with ``continues`` to carry on in).

    :param continues: the command carries on in an output of its kind without ``overwrite``
        (a study, a ``--resume``): such an output is accepted as it is.
    """
    check_inputs(out, inputs, option)
    path = Path(out)
    if not os.path.lexists(path):
        return False
    if path.is_symlink() or not path.is_dir():
        raise OutputError(f"{option} {out}: is a file, not a directory vicdata wrote; it is left as it is: "
                          "choose another " + option)
    try:
        empty = not any(path.iterdir())
    except OSError as exc:
        raise OutputError(f"{option} {out}: cannot be read ({exc.strerror or exc})") from None
    if empty:
        return False
    found = kind_of(path)
    if found is None:
        raise OutputError(f"{option} {out}: holds files vicdata did not write (no {MARKER}); it is left as it "
                          f"is: choose a new or empty directory")
    if found != kind:
        raise OutputError(f"{option} {out}: holds a vicdata {found}, not a {kind}; it is left as it is: "
                          f"choose another {option}")
    if not overwrite and not continues:
        raise OutputError(f"{option} {out}: holds a vicdata {kind} already; pass --overwrite to replace it")
    return True


def user_files(path: str | Path) -> list[str]:
    """The top-level entries of the output ``path`` that vicdata did not write (kept on replace):
    everything its marker does not list (all of them if the marker lists nothing readable)."""
    data = _marker(Path(path))
    ours = set((data or {}).get("files") or ()) | {MARKER}
    return sorted(p.name for p in Path(path).iterdir() if p.name not in ours)


def clear(out: str | Path, kind: str) -> None:
    """Remove what vicdata wrote in the ``kind`` output ``out`` (only the entries its marker
    lists; files a user added stay): for a command that writes in place after :func:`claim`
    allowed the replacement."""
    path = Path(out)
    data = _marker(path)
    if data is None or data["kind"] != kind:
        raise OutputError(f"{out}: is not a vicdata {kind}; it is left as it is")
    keep = set(user_files(path))
    for entry in path.iterdir():
        if entry.name in keep or entry.name == MARKER:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def replace(final: Path, out: Path, kind: str) -> None:
    """Put the finished output ``final`` (marked here) at ``out``: ``out`` must be absent, empty or
    an output of the same kind (checked again now, as a folder may have appeared since the run
    started). The old output is moved aside first and deleted last, so ``out`` never holds a
    partial one; files a user added to the old output are moved into the new one."""
    out = Path(out)
    mark(final, kind)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not os.path.lexists(out):
        os.replace(final, out)
        return
    claim(out, kind, overwrite=True)
    old = out.parent / f".{out.name}.old"
    if os.path.lexists(old):                    # a run killed while replacing left its old output
        if old.is_symlink() or not old.is_dir() or (kind_of(old) is None and any(old.iterdir())):
            raise OutputError(f"{old}: in the way, and not an output vicdata wrote; move it away, then run again")
        shutil.rmtree(old)
    keep = user_files(out)
    os.replace(out, old)
    os.replace(final, out)
    for name in keep:
        target = out / name if not os.path.lexists(out / name) else out / f"{name}.kept"
        os.replace(old / name, target)
    shutil.rmtree(old, ignore_errors=True)
