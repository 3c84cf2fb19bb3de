"""Property-based fuzzing of what users bring: surface specs, mapping files, MCAP logs, datasets.

Whatever the input, the answer is the product's own error in one line naming the file (or a
result); never a traceback, never a partial dataset at ``--out``. ``make test`` runs a bounded
number of examples (derandomised, well under a minute); ``make fuzz`` (``VICDATA_FUZZ=1``) fifty
times as many, new ones each run.
"""
from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from vicdata.data.load import _cache_key, cache_dir, frame_files, load_dataset
from vicdata.data.validate import validate
from vicdata.errors import VicdataError
from vicdata.flight.ingest import ingest
from vicdata.flight.mapping import load_mapping
from vicdata.flight.mcap_io import read_log
from vicdata.surfaces import load_surfaces

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT / "datasets" / "flights-synthetic" / "flight-00.mcap"
SPEC = {"name": "fuzz", "patches": [{"length": 1.5, "friction": 0.3}, {"length": 1.5, "friction": 0.7,
                                                                          "offset": 0.01, "tilt_deg": 5.0}]}
MAPPING = {"topics": {"odometry": "/odom", "wrench": "/ft"}, "ft_tare": "none", "twist_frame": "body",
           "gain_ranges": {"k_l": [20, 150], "k_a": [10, 24]}}

FUZZ = os.environ.get("VICDATA_FUZZ", "") == "1"
"""``make fuzz``: 50 times the examples of ``make test``, not derandomised (new cases each run)."""
SCALE = 50 if FUZZ else 1
settings.register_profile("vicdata", deadline=None, derandomize=not FUZZ, database=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
settings.load_profile("vicdata")

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(allow_nan=True),
                    st.text(max_size=12))
documents = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                          st.dictionaries(st.text(max_size=10), inner, max_size=4)),
                         max_leaves=12)


def _mutations(base: dict) -> st.SearchStrategy:
    """A valid document with one value replaced, one key dropped or one key added, anywhere."""
    def paths(doc, prefix=()):
        yield prefix
        if isinstance(doc, dict):
            for k, v in doc.items():
                yield from paths(v, prefix + (k,))
        elif isinstance(doc, list):
            for i, v in enumerate(doc):
                yield from paths(v, prefix + (i,))
    where = list(paths(base))[1:]

    @st.composite
    def mutate(draw):
        doc = json.loads(json.dumps(base))
        path = draw(st.sampled_from(where))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "drop", "add"]))
        if action == "replace" or isinstance(parent, list):
            parent[path[-1]] = draw(documents)
        elif action == "drop":
            del parent[path[-1]]
        else:
            parent[draw(st.text(min_size=1, max_size=8))] = draw(documents)
        return doc
    return mutate()


def _text(doc) -> str:
    return yaml.safe_dump(doc, allow_unicode=True)


def _one_line_naming(exc: Exception, name: str) -> None:
    text = str(exc)
    assert "\n" not in text.strip() and name in text, text


DOCUMENTS = {"wall.yaml": (load_surfaces, SPEC), "rig.yaml": (load_mapping, MAPPING)}
"""A surface spec and a mapping file: the reader and a valid document to mutate."""


@pytest.mark.parametrize("name", sorted(DOCUMENTS))
@given(data=st.data(), raw=st.binary(max_size=64))
@settings(max_examples=60 * SCALE)
def test_any_spec_or_mapping_file_is_read_or_refused_in_one_line(tmp_path_factory, name, data, raw):
    read, valid = DOCUMENTS[name]
    doc = data.draw(st.one_of(documents, _mutations(valid)))
    path = tmp_path_factory.mktemp("doc") / name
    for content in (_text(doc).encode(), raw):
        path.write_bytes(content)
        try:
            read(path)
        except VicdataError as exc:
            _one_line_naming(exc, name)


@pytest.fixture(scope="module")
def log_bytes() -> bytes:
    return LOG.read_bytes()


@given(data=st.data())
@settings(max_examples=12 * SCALE)
def test_a_damaged_log_ingests_cleanly_or_is_refused_in_one_line(tmp_path_factory, log_bytes, data):
    kind = data.draw(st.sampled_from(["random", "truncated", "flipped"]))
    if kind == "random":
        content = data.draw(st.binary(max_size=4096))
    elif kind == "truncated":
        content = log_bytes[:data.draw(st.integers(0, len(log_bytes) - 1))]
    else:
        buf = bytearray(log_bytes)
        for _ in range(data.draw(st.integers(1, 8))):
            i = data.draw(st.integers(0, len(buf) - 1))
            buf[i] ^= 1 << data.draw(st.integers(0, 7))
        content = bytes(buf)
    tmp = tmp_path_factory.mktemp("log")
    path = tmp / "flight.mcap"
    path.write_bytes(content)
    try:
        read_log(path)
    except VicdataError as exc:
        _one_line_naming(exc, "flight.mcap")
    out = tmp / "ds"
    try:
        ingest([path], out, salvage=data.draw(st.booleans()))
    except VicdataError as exc:
        _one_line_naming(exc, "flight.mcap" if "flight.mcap" in str(exc) else str(out))
        assert not out.exists()                        # nothing published
    else:
        assert validate(out) == []


DAMAGE = ("info.json", "stats.json", "parquet", "cache")


@given(data=st.data())
@settings(max_examples=16 * SCALE)
def test_a_damaged_dataset_loads_or_is_refused_in_one_line(tiny_dataset, tmp_path_factory, data):
    root = tmp_path_factory.mktemp("ds") / "d"
    shutil.copytree(tiny_dataset, root)
    target = data.draw(st.sampled_from(DAMAGE))
    if target in ("info.json", "stats.json"):
        path = root / "meta" / target
        doc = json.loads(path.read_text())
        if data.draw(st.booleans()):
            path.write_bytes(data.draw(st.binary(max_size=200)))
        else:
            key = data.draw(st.sampled_from(sorted(doc)))
            doc[key] = data.draw(documents)
            path.write_text(json.dumps(doc, default=str))
    elif target == "parquet":
        path = data.draw(st.sampled_from(sorted((root / "data").rglob("*.parquet"))))
        buf = bytearray(path.read_bytes())
        cut = data.draw(st.integers(0, len(buf)))
        if data.draw(st.booleans()):
            buf = buf[:cut]
        else:
            for _ in range(4):
                i = data.draw(st.integers(0, len(buf) - 1))
                buf[i] ^= 0xFF
        path.write_bytes(bytes(buf))
    else:
        ds = load_dataset(root, "all")                 # build the column cache, then damage it
        ds.numpy("observation.state")
        caches = sorted((cache_dir() / _cache_key(root, frame_files(root))).glob("*.npy"))   # this copy's
        assert caches
        path = data.draw(st.sampled_from(caches))
        path.write_bytes(data.draw(st.binary(max_size=256)))
    try:
        ds = load_dataset(root, "all")
        for col in ("observation.state", "action"):
            if col in ds.features:
                values = ds.numpy(col)
                if target == "cache":                  # a damaged cache entry is rebuilt: the same frames
                    assert np.array_equal(values, load_dataset(tiny_dataset, "all").numpy(col))
    except VicdataError as exc:
        text = str(exc)
        assert "\n" not in text.strip() and str(root) in text, text
    problems = validate(root)
    assert isinstance(problems, list)


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """A rosbag2 directory of the committed log (2 files) and its metadata as data."""
    from vicdata.flight.rosbag2 import write_rosbag2

    out = write_rosbag2(LOG, tmp_path_factory.mktemp("bag") / "bag", max_bag_duration_s=4.0)["dir"]
    return out, yaml.safe_load((out / "metadata.yaml").read_text())


@given(data=st.data())
@settings(max_examples=16 * SCALE)
def test_any_rosbag2_metadata_is_read_or_refused_in_one_line(tmp_path_factory, bag, data):
    """Random documents and mutations of a real ``metadata.yaml``: the recording ingests, or the
    answer is one line naming the directory or a file in it; nothing is published otherwise."""
    src, meta = bag
    doc = data.draw(st.one_of(documents, _mutations(meta)))
    tmp = tmp_path_factory.mktemp("rec")
    shutil.copytree(src, tmp / "bag")
    (tmp / "bag" / "metadata.yaml").write_text(_text(doc))
    out = tmp / "ds"
    try:
        ingest([tmp / "bag"], out, salvage=data.draw(st.booleans()))
    except VicdataError as exc:
        _one_line_naming(exc, "bag")
        assert not out.exists()
    else:
        assert validate(out) == []
