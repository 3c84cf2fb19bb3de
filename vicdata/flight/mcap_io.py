"""Reading MCAP logs into per-topic message lists, with an honest answer on damaged files.

Files are read with the non-seeking reader (``log_time_order=False``): it yields every message
before a damaged region, then raises; a truncated file defeats the indexed reader before the
first message. The one boundary catches broadly and reports the byte offset.
"""
from __future__ import annotations

import gc
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import json
from types import SimpleNamespace

from mcap.decoder import DecoderFactory as _DecoderFactory
from mcap.reader import NonSeekingReader, SeekingReader
from mcap_ros2.decoder import DecoderFactory

from vicdata.errors import VicdataError
from vicdata.flight.ros_messages import ros2_type


def _namespace(value):
    if isinstance(value, dict):
        return SimpleNamespace(**{k: _namespace(v) for k, v in value.items()})
    if isinstance(value, list):
        return [_namespace(v) for v in value]
    return value


class JsonDecoderFactory(_DecoderFactory):
    """JSON channels: each message is a JSON object with the fields of the ROS message its
    schema names (e.g. ``{"header": {"stamp": {"sec", "nanosec"}, ...}, "wrench": ...}``),
    decoded to attribute access so one extraction serves both encodings."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "json":
            return None
        return lambda data: _namespace(json.loads(data))


class LogError(VicdataError):
    """A log that cannot be read (damaged, truncated) or lacks what the mapping expects."""


@dataclass
class TopicMessages:
    datatype: str
    encoding: str = ""
    log_time: list = field(default_factory=list)      # [ns], integers (float seconds would lose 0.2 us)
    messages: list = field(default_factory=list)


@dataclass
class LogRead:
    path: Path
    topics: dict[str, TopicMessages]
    damaged: str | None = None
    """None, or where the file broke (byte offset, messages read before it)."""
    messages: int = 0
    bytes_read: int = 0
    counts: tuple | None = None
    """:func:`summary_counts` of the file, when it was read through its summary."""
    notes: list = field(default_factory=list)
    """What a recording's metadata says that its files do not hold (counts), when accepted."""


_UNDECODED = object()
MAGIC = b"\x89MCAP0\r\n"
"""The first eight bytes of every MCAP file (the format's magic)."""


class SchemaDecoderFactory(_DecoderFactory):
    """ROS 2 decoders cached by what a schema says (its name, encoding and definition), not by
    its id: ids differ between files (the split files of a recording), definitions do not, so
    each definition is parsed once per process. (mcap_ros2's own factory caches by id.)"""

    _cache: dict = {}

    def decoder_for(self, message_encoding, schema):
        if schema is None:
            return None
        key = (message_encoding, schema.name, schema.encoding, bytes(schema.data))
        if key not in self._cache:
            if len(self._cache) > 256:
                self._cache.clear()
            self._cache[key] = DecoderFactory().decoder_for(message_encoding, schema)
        return self._cache[key]


def _factories() -> list:
    """The decoder factories of one file."""
    return [SchemaDecoderFactory(), JsonDecoderFactory()]


@contextmanager
def _collector_paused():
    """Python's cyclic collector off while messages are gathered: each decoded message is a
    tree of objects (no cycles; reference counting frees them), and the collector would walk
    every one kept so far each time it runs (a 10 s log reads in 0.12 s instead of 0.22 s)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _collect(path: Path, records) -> LogRead:
    """Messages of ``records(stream)`` — (schema, channel, message, decoded or ``_UNDECODED``) —
    gathered per topic; a reader's failure is reported with where it happened, not raised."""
    with _collector_paused():
        return _gather(path, records)


def _gather(path: Path, records) -> LogRead:
    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise LogError(f"{path}: cannot open ({exc.strerror})") from None
    out: dict[str, TopicMessages] = {}
    count = 0
    with stream:
        head = stream.read(len(MAGIC))
        if head != MAGIC:
            what = "it is empty" if not head else f"it starts with {head!r}"
            raise LogError(f"{path}: not an MCAP file ({what}; an MCAP file starts with {MAGIC!r})")
        stream.seek(0)
        try:
            for schema, channel, message, decoded in records(stream):
                t = out.get(channel.topic)
                if t is None:
                    t = out[channel.topic] = TopicMessages(schema.name if schema else "?", channel.message_encoding)
                t.log_time.append(message.log_time)
                if decoded is not _UNDECODED:
                    t.messages.append(decoded)
                count += 1
            return LogRead(path, out, None, count, stream.tell())
        except Exception as exc:  # noqa: BLE001 - the readers raise struct.error, EndOfFile, ZstdError...
            offset = stream.tell()
            kind = f"{type(exc).__module__}.{type(exc).__name__}".replace("builtins.", "")
            where = f"damaged at byte {offset} of {path.stat().st_size} after {count} messages ({kind})"
            return LogRead(path, out, where, count, offset)


def _topic_list(topics: set[str] | None):
    return sorted(topics) if topics is not None else None


def _indexed(topics: set[str] | None, seen: dict | None = None):
    """Records through the file's chunk indexes: chunks that hold only other channels (camera
    frames, point clouds) are skipped unread; a file without a usable summary fails. The
    summary's counts go into ``seen["counts"]`` (:func:`_counts`)."""
    def records(stream):
        reader = SeekingReader(stream, decoder_factories=_factories())
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            raise LogError("no chunk index")
        if seen is not None:
            seen["counts"] = _counts(summary)
        return reader.iter_decoded_messages(topics=_topic_list(topics), log_time_order=False)
    return records


def _streamed(topics: set[str] | None):
    """Records read one after another: every message before a damaged region."""
    def records(stream):
        reader = NonSeekingReader(stream, decoder_factories=_factories())
        return reader.iter_decoded_messages(topics=_topic_list(topics), log_time_order=False)
    return records


def read_log(path: str | Path, topics: set[str] | None = None) -> LogRead:
    """All decoded messages (of ``topics``, or all) in ``path``; damage is reported, not raised.

    An intact file is read through its index (only the chunks of ``topics``); a damaged or
    unindexed one is streamed record by record up to the damage."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: cannot open (No such file or directory)")
    seen: dict = {}
    indexed = _collect(path, _indexed(topics, seen))
    indexed.counts = seen.get("counts")
    return indexed if indexed.damaged is None else _collect(path, _streamed(topics))


def scan_log(path: str | Path, decode_types: set[str]) -> LogRead:
    """Every channel's log times, and decoded messages only of channels whose schema is in
    ``decode_types`` (either spelling of a type) (nothing else is decoded: images and point clouds cost only their bytes)."""
    decoders: dict[int, object] = {}
    factories = _factories()
    wanted = {ros2_type(t) for t in decode_types}

    def records(stream):
        for schema, channel, message in NonSeekingReader(stream).iter_messages(log_time_order=False):
            if channel.id not in decoders:
                decoders[channel.id] = next((d for f in factories if schema and ros2_type(schema.name) in wanted
                                             and (d := f.decoder_for(channel.message_encoding, schema))), None)
            decode = decoders[channel.id]
            yield schema, channel, message, decode(message.data) if decode is not None else _UNDECODED
    return _collect(Path(path), records)


def summary_counts(path: str | Path) -> tuple[int, dict[str, int], tuple[int, int]] | None:
    """(messages, {topic: messages}, (first, last) log time [ns]) from the file's summary
    statistics, without reading a message; None when the file has no usable summary (damaged,
    or written without one)."""
    try:
        with open(path, "rb") as stream:
            summary = SeekingReader(stream).get_summary()
    except Exception:  # noqa: BLE001 - a damaged file: the readers raise many types
        return None
    return _counts(summary)


def _counts(summary) -> tuple[int, dict[str, int], tuple[int, int]] | None:
    if summary is None or summary.statistics is None:
        return None
    per: dict[str, int] = {}
    for cid, n in summary.statistics.channel_message_counts.items():
        channel = summary.channels.get(cid)
        if channel is not None:
            per[channel.topic] = per.get(channel.topic, 0) + n
    st = summary.statistics
    return st.message_count, per, (st.message_start_time, st.message_end_time)


def list_topics(path: str | Path) -> dict[str, str]:
    """topic -> datatype of every channel readable in ``path``."""
    log = read_log(path)
    return {t: m.datatype for t, m in log.topics.items()}
