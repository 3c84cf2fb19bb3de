"""Reading MCAP logs into per-topic message lists, with an honest answer on damaged files.

Files are read with the non-seeking reader (``log_time_order=False``): it yields every message
before a damaged region, then raises; a truncated file defeats the indexed reader before the
first message (DESIGN §8). The one boundary catches broadly and reports the byte offset.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import json
from types import SimpleNamespace

from mcap.decoder import DecoderFactory as _DecoderFactory
from mcap.reader import NonSeekingReader, SeekingReader
from mcap_ros2.decoder import DecoderFactory

from vicdata.errors import VicdataError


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


def _damaged(path: Path, topics: dict, stream, exc: Exception, count: int) -> LogRead:
    """What was read before the reader failed, and where it failed."""
    offset = stream.tell()
    kind = f"{type(exc).__module__}.{type(exc).__name__}".replace("builtins.", "")
    where = f"damaged at byte {offset} of {path.stat().st_size} after {count} messages ({kind})"
    return LogRead(path, topics, where, count, offset)


def _read_indexed(path: Path, topics: set[str] | None) -> LogRead | None:
    """The messages of ``topics`` through the file's chunk indexes: chunks that hold only other
    channels (camera frames, point clouds) are skipped unread. None where the file has no
    usable summary or any record fails to read (the caller then streams the file)."""
    out: dict[str, TopicMessages] = {}
    count = 0
    try:
        with open(path, "rb") as stream:
            reader = SeekingReader(stream, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
            if reader.get_summary() is None or not reader.get_summary().chunk_indexes:
                return None
            for schema, channel, message, decoded in reader.iter_decoded_messages(
                    topics=sorted(topics) if topics is not None else None, log_time_order=False):
                t = out.get(channel.topic)
                if t is None:
                    t = out[channel.topic] = TopicMessages(schema.name if schema else "?", channel.message_encoding)
                t.log_time.append(message.log_time)
                t.messages.append(decoded)
                count += 1
            return LogRead(path, out, None, count, path.stat().st_size)
    except Exception:  # noqa: BLE001 - any failure: fall back to the streaming reader, which locates it
        return None


def read_log(path: str | Path, topics: set[str] | None = None) -> LogRead:
    """All decoded messages (of ``topics``, or all) in ``path``; damage is reported, not raised.

    An intact file is read through its index (only the chunks of ``topics``); a damaged or
    unindexed one is streamed record by record up to the damage (DESIGN §8)."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: cannot open (No such file or directory)")
    indexed = _read_indexed(path, topics)
    if indexed is not None:
        return indexed
    out: dict[str, TopicMessages] = {}
    count = 0
    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise LogError(f"{path}: cannot open ({exc.strerror})") from None
    with stream:
        reader = NonSeekingReader(stream, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        try:
            for schema, channel, message, decoded in reader.iter_decoded_messages(
                    topics=sorted(topics) if topics is not None else None, log_time_order=False):
                t = out.get(channel.topic)
                if t is None:
                    t = out[channel.topic] = TopicMessages(schema.name if schema else "?")
                t.log_time.append(message.log_time)
                t.messages.append(decoded)
                count += 1
            return LogRead(path, out, None, count, stream.tell())
        except Exception as exc:  # noqa: BLE001 - the reader raises struct.error, EndOfFile, ZstdError...
            return _damaged(path, out, stream, exc, count)


def scan_log(path: str | Path, decode_types: set[str]) -> LogRead:
    """Every channel's log times, and decoded messages only of channels whose schema is in
    ``decode_types`` (nothing else is decoded: images and point clouds cost only their bytes)."""
    path = Path(path)
    out: dict[str, TopicMessages] = {}
    decoders: dict[int, object] = {}
    factories = [DecoderFactory(), JsonDecoderFactory()]
    count = 0
    try:
        stream = open(path, "rb")
    except OSError as exc:
        raise LogError(f"{path}: cannot open ({exc.strerror})") from None
    with stream:
        reader = NonSeekingReader(stream)
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                t = out.get(channel.topic)
                if t is None:
                    t = out[channel.topic] = TopicMessages(schema.name if schema else "?")
                    t.encoding = channel.message_encoding
                    if t.datatype in decode_types:
                        decoders[channel.id] = next((d for f in factories
                                                     if (d := f.decoder_for(channel.message_encoding, schema))), None)
                t.log_time.append(message.log_time)
                decode = decoders.get(channel.id)
                if decode is not None:
                    t.messages.append(decode(message.data))
                count += 1
            return LogRead(path, out, None, count, stream.tell())
        except Exception as exc:  # noqa: BLE001 - as in read_log
            return _damaged(path, out, stream, exc, count)


def list_topics(path: str | Path) -> dict[str, str]:
    """topic -> datatype of every channel readable in ``path``."""
    log = read_log(path)
    return {t: m.datatype for t, m in log.topics.items()}
