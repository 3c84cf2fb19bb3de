"""A recording: one MCAP file, a rosbag2 directory, or the split files of one recording.

``ros2 bag record -s mcap`` writes a directory with ``metadata.yaml`` and one or more ``.mcap``
files (split by ``--max-bag-duration`` / ``--max-bag-size``, named ``NAME_0.mcap``,
``NAME_1.mcap``...; each file has its own channel ids). A recording is read as one log: channels
are joined by topic name and type (either spelling, ``pkg/msg/Type`` or ``pkg/Type``) and every
topic's messages merged in log-time order.

What names a recording (:func:`recordings`):

- a directory: a rosbag2 recording; its ``metadata.yaml`` names the files, and the counts it
  gives (per file, per topic) are checked against what the files hold;
- ``.mcap`` files named ``STEM_0.mcap``, ``STEM_1.mcap``... (N from 0 without a gap, the same
  STEM, one directory): the split files of one recording (rosbag2's names), joined in N order;
  they must follow one another in time (each within ``SPLIT_SLACK_S`` of the previous one's
  end) and agree on topic types. Other numbered names (``flight_1.mcap``,
  ``run_2024_05_01.mcap``) are recordings of their own;
- any other file: a recording of its own.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vicdata import documents
from vicdata.flight.mcap_io import LogError, LogRead, TopicMessages, read_log, scan_log, summary_counts
from vicdata.flight.ros_messages import ros2_type
from vicdata.flight.timeseries import clock_jump, clock_step

METADATA = "metadata.yaml"
SPLIT = re.compile(r"^(?P<stem>.+)_(?P<index>\d+)\.mcap$")
SPLIT_SLACK_S = 1.0
"""Split files of one recording follow one another: the next starts at most this long after
the previous one ends (every topic streams at 10 Hz or more) and overlaps it by at most this."""


@dataclass(frozen=True)
class Recording:
    """What the user named (``path``: a file, a directory, or the first split file) and its files."""

    path: Path
    files: tuple[Path, ...]
    metadata: dict | None = None
    """``rosbag2_bagfile_information`` of a directory's ``metadata.yaml``."""

    @property
    def name(self) -> str:
        """The recording's name (``.`` resolved: the directory's own name)."""
        return self.path.resolve().name


@dataclass
class FileRead:
    path: Path
    messages: int | None
    """Messages in the file (None: not known, only some topics were read of a file without a summary)."""
    bytes_read: int
    first_ns: int | None
    last_ns: int | None
    topics: dict[str, int] = field(default_factory=dict)
    damaged: str | None = None


def _metadata(directory: Path) -> dict:
    meta = directory / METADATA
    if not meta.is_file():
        found = sorted(p.name for p in directory.glob("*.mcap"))
        hint = (f"it holds {', '.join(found)}: pass them as files, or recreate it with `ros2 bag reindex {directory}`"
                if found else "it holds no .mcap file either")
        raise LogError(f"{directory}: a directory without {METADATA} is not a rosbag2 recording ({hint})")
    doc = documents.load(meta, LogError, "rosbag2 metadata", documents.MACHINE_LOADER)
    info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise LogError(f"{meta}: expected a mapping with rosbag2_bagfile_information (as `ros2 bag record` writes)")
    storage = info.get("storage_identifier")
    if storage != "mcap":
        raise LogError(f"{meta}: storage_identifier {storage!r}: vicdata reads mcap recordings "
                       "(convert with `ros2 bag convert`)")
    mode = str(info.get("compression_mode") or "").upper()
    if mode in ("FILE", "MESSAGE"):
        what = "each file is compressed whole" if mode == "FILE" else "each message is compressed"
        raise LogError(f"{meta}: compression_mode {mode} ({info.get('compression_format') or '?'}): {what} by "
                       "rosbag2; decompress the recording first (`ros2 bag convert` with an output options file "
                       "without compression)")
    names = info.get("relative_file_paths")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise LogError(f"{meta}: relative_file_paths: expected a list of file names, got {names!r}")
    files = [directory / Path(n).name for n in names]
    missing = [f.name for f in files if not f.is_file()]
    if missing:
        raise LogError(f"{meta}: names {', '.join(missing)}, which {'is' if len(missing) == 1 else 'are'} missing "
                       f"from {directory} (it holds {', '.join(sorted(p.name for p in directory.glob('*.mcap'))) or 'no .mcap file'})")
    return info


def recordings(paths) -> list[Recording]:
    """The recordings ``paths`` name (see the module docstring), in the order given; a file
    named twice (directly, by a directory, or by a split group) is one line."""
    found: dict = {}                                   # key -> Recording, or a split group's files
    for p in map(Path, paths):
        if not p.exists():
            raise LogError(f"{p}: cannot open (No such file or directory)")
        m = SPLIT.match(p.name) if p.is_file() else None
        if m:
            found.setdefault(("split", p.parent.resolve(), m["stem"]), []).append((int(m["index"]), p))
            continue
        key = p.resolve()
        if key in found:
            raise LogError(f"{p}: given twice; name each recording once")
        if p.is_dir():
            info = _metadata(p)
            found[key] = Recording(p, tuple(p / Path(n).name for n in info["relative_file_paths"]), info)
        else:
            found[key] = Recording(p, (p,))
    result: list[Recording] = []
    for key, item in found.items():
        if isinstance(item, Recording):
            result.append(item)
            continue
        files = sorted(item)
        indices = [i for i, _ in files]
        twice = [f for (i, f), (j, _) in zip(files[1:], files) if i == j]
        if twice:
            raise LogError(f"{twice[0]}: given twice; name each recording once")
        if indices == list(range(len(files))):     # NAME_0, NAME_1...: rosbag2's splits of one recording
            result.append(Recording(files[0][1], tuple(f for _, f in files)))
        else:                                      # flight_1.mcap, run_2024_05_01.mcap: recordings of their own
            result += [Recording(f, (f,)) for _, f in files]
    seen: dict[Path, Path] = {}
    for rec in result:
        for f in rec.files:
            where = seen.setdefault(f.resolve(), rec.path)
            if where is not rec.path:
                raise LogError(f"{f}: given twice (in {where} and in {rec.path}); name each recording once")
    return result


def _join(rec: Recording, reads: list[LogRead]) -> LogRead:
    """One LogRead of a recording's files: topics joined by name and type, merged by log time."""
    topics: dict[str, TopicMessages] = {}
    for read in reads:
        for name, tm in read.topics.items():
            have = topics.get(name)
            if have is None:
                topics[name] = TopicMessages(tm.datatype, tm.encoding, list(tm.log_time), list(tm.messages))
                continue
            if ros2_type(have.datatype) != ros2_type(tm.datatype):
                raise LogError(f"{read.path}: topic {name} is {tm.datatype} here and {have.datatype} in "
                               f"{reads[0].path.name}: not files of one recording")
            have.log_time.extend(tm.log_time)
            have.messages.extend(tm.messages)
    for tm in topics.values():                       # merged in log-time order (stable: ties keep file order)
        order = np.argsort(np.asarray(tm.log_time, dtype=np.int64), kind="stable")
        if np.any(order[1:] < order[:-1]):
            tm.log_time = [tm.log_time[i] for i in order]
            if len(tm.messages) == len(order):
                tm.messages = [tm.messages[i] for i in order]
    damaged = "; ".join(r.damaged if len(reads) == 1 else f"{r.path.name} {r.damaged}"
                        for r in reads if r.damaged) or None
    return LogRead(rec.path, topics, damaged, sum(r.messages for r in reads), sum(r.bytes_read for r in reads))


def _file_read(read: LogRead, every_topic: bool) -> FileRead:
    """A file's figures: its counts from its summary (every topic, read or not), else from what
    was read (``every_topic``: all of it)."""
    times = [t for tm in read.topics.values() for t in (tm.log_time[:1] + tm.log_time[-1:])]
    counts = (read.counts or summary_counts(read.path)) if read.damaged is None else None
    if counts is None:
        topics = {n: len(tm.log_time) for n, tm in read.topics.items()}
        counts = (read.messages if every_topic else None, topics, None)      # None: some topics only
    span = counts[2] if counts[2] and counts[0] else (min(times, default=None), max(times, default=None))
    return FileRead(read.path, counts[0], read.bytes_read, span[0], span[1], counts[1], read.damaged)


def _check_sequence(rec: Recording, files: list[FileRead]) -> None:
    """Split files follow one another in time: none starts before the previous one ends, and
    (without a metadata.yaml, which alone lists the files: a recording can be paused)
    none starts long after it."""
    held = [f for f in files if f.first_ns is not None]          # an empty split file has no span
    for a, b in zip(held, held[1:]):
        gap = (b.first_ns - a.last_ns) * 1e-9
        late = gap > SPLIT_SLACK_S and rec.metadata is None and not a.damaged   # damage ends a file early
        if late or gap < -SPLIT_SLACK_S:
            how = f"starts {gap:.1f} s after it ends" if gap > 0 else f"starts {-gap:.1f} s before it ends"
            raise LogError(f"{b.path}: {how} {a.path.name}: not files of one recording (split files follow "
                           f"one another within {SPLIT_SLACK_S:g} s); pass them as separate recordings "
                           "with other names")


def _entries(info: dict, key: str) -> list[dict]:
    """The mappings listed under ``key`` (other shapes are not counts to check)."""
    value = info.get(key)
    return [e for e in value if isinstance(e, dict)] if isinstance(value, list) else []


def _count(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _check_counts(rec: Recording, files: list[FileRead], salvage: bool) -> list[str]:
    """metadata.yaml's counts against the files; returns notes (salvage) or raises."""
    info, problems = rec.metadata, []
    listed = {Path(f["path"]).name: f for f in _entries(info, "files") if isinstance(f.get("path"), str)}
    for f in files:
        want = listed.get(f.path.name, {}).get("message_count")
        if _count(want) and f.messages is not None and want != f.messages:
            kind = "short" if f.messages < want else "longer than listed"
            problems.append(f"{f.path.name} holds {f.messages} messages, {METADATA} says {want} ({kind})")
    if any(f.messages is None for f in files):       # only some topics were counted
        files = []
    counts: dict[str, int] = {}
    for f in files:
        for name, n in f.topics.items():
            counts[name] = counts.get(name, 0) + n
    for entry in _entries(info, "topics_with_message_count") if files else []:
        topic = entry.get("topic_metadata")
        name, want = topic.get("name") if isinstance(topic, dict) else None, entry.get("message_count")
        if isinstance(name, str) and _count(want) and counts.get(name, 0) != want:
            problems.append(f"topic {name}: {counts.get(name, 0)} messages, {METADATA} says {want}")
    if problems and not salvage:
        raise LogError(f"{rec.path}: {'; '.join(problems[:3])}{'; ...' if len(problems) > 3 else ''}: the files "
                       "are not the recording its metadata describes; pass --salvage to read what they hold")
    return problems


def clock_back(rec: Recording, reads: list[LogRead], salvage: bool) -> dict[str, dict]:
    """Topics whose log time goes back within a file (:func:`vicdata.flight.timeseries.clock_jump`,
    in the order the file holds them; split files that overlap are ``_check_sequence``'s):
    refused in one line naming the recording, the topic and where; with ``salvage`` each such
    topic keeps its messages before the step (cut in ``reads``, later files included) and the
    step is returned per topic (seconds from the recording's first message)."""
    firsts = [tm.log_time[0] for r in reads for tm in r.topics.values() if tm.log_time]
    origin = min(firsts) if firsts else 0
    out: dict[str, dict] = {}
    for k, read in enumerate(reads):
        for name, tm in sorted(read.topics.items()):
            if name in out:                     # cut in an earlier file: nothing of it is kept here
                tm.log_time, tm.messages = [], []
                continue
            jump = clock_jump((np.asarray(tm.log_time, dtype=np.int64) - origin) * 1e-9)
            if jump is None:
                continue
            i, before, after = jump
            if not salvage:
                raise LogError(f"{read.path if len(reads) > 1 else rec.path}: "
                               f"{clock_step(f'topic {name}: the recorder clock (log time)', jump)}")
            out[name] = {"clock": "log", "at_s": before, "back_s": before - after}
            if len(tm.messages) == len(tm.log_time):
                tm.messages = tm.messages[:i]
            tm.log_time = tm.log_time[:i]
    return out


def read_recording(rec: Recording, topics: set[str] | None = None, salvage: bool = False
                   ) -> tuple[LogRead, list[FileRead], list[str], dict[str, dict]]:
    """The recording's messages (of ``topics``, or all) as one log, each file's figures, the
    count mismatches accepted under ``salvage``, and the topics whose log time goes back, cut
    before the step under ``salvage`` (:func:`clock_back`; refused without it)."""
    reads = [read_log(f, topics) for f in rec.files]
    back = clock_back(rec, reads, salvage)
    return (*_finish(rec, reads, salvage, every_topic=topics is None), back)


def scan_recording(rec: Recording, decode_types: set[str]) -> tuple[LogRead, list[FileRead], list[str]]:
    """:func:`vicdata.flight.mcap_io.scan_log` over the recording's files, joined."""
    return _finish(rec, [scan_log(f, decode_types) for f in rec.files], salvage=True, every_topic=True)


def _finish(rec, reads, salvage, every_topic):
    files = [_file_read(r, every_topic) for r in reads]
    if len(files) > 1:
        _check_sequence(rec, files)
    notes = _check_counts(rec, files, salvage) if rec.metadata is not None else []
    return _join(rec, reads), files, notes
