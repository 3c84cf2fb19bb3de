"""Property-based fuzzing of what users bring: every kind of document vicdata reads (surface specs,
mapping files, ``--sim`` overrides, recipes, feature-pipeline specs, a dataset's ``info.json``,
``stats.json`` and ``vicdata.json``, a staged run's ``plan.json``, a model's ``config.json``, an
export's ``policy.json``, rosbag2's ``metadata.yaml``), MCAP logs and datasets.

Whatever the input — random documents, mutations of a valid one (a value replaced, a key dropped
or added), random bytes, damaged bytes of a valid file, and hostile texts (a key twice, an alias
bomb, nesting 10 000 deep, a 5000-digit number, bytes that are not UTF-8) — the answer is the
product's own error in one line naming the file (or a result); never another exception, never a
hang, never a partial dataset at ``--out``. ``make test`` runs a bounded number of examples
(derandomised, a few seconds); ``make fuzz`` (``VICDATA_FUZZ=1``) about 50 000 in all (25 to
400 times as many per reader), new ones each run, and prints how many examples each reader got (also with
``--hypothesis-show-statistics``): each reader's count is in :data:`KINDS` and :func:`examples`.
"""
from __future__ import annotations

import collections
import json
import os
import shutil
import sys
import time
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
"""``make fuzz``: many more examples than ``make test`` (:func:`examples`), not derandomised (new cases each run)."""
COUNTS: collections.Counter = collections.Counter()
"""Examples run per reader (printed at the end of the module)."""


def examples(normal: int, fuzz: int) -> int:
    """Examples of a reader: ``normal`` in ``make test``, ``fuzz`` in ``make fuzz`` (cheap readers
    get more, readers that ingest a log or load a dataset fewer: about 50 000 in all in under 30 min)."""
    return fuzz if FUZZ else normal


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
@settings(max_examples=examples(60, 4000))
def test_any_spec_or_mapping_file_is_read_or_refused_in_one_line(tmp_path_factory, name, data, raw):
    read, valid = DOCUMENTS[name]
    COUNTS[name] += 1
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
@settings(max_examples=examples(12, 300))
def test_a_damaged_log_ingests_cleanly_or_is_refused_in_one_line(tmp_path_factory, log_bytes, data):
    COUNTS["flight.mcap"] += 1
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
@settings(max_examples=examples(16, 400))
def test_a_damaged_dataset_loads_or_is_refused_in_one_line(tiny_dataset, tmp_path_factory, data):
    root = tmp_path_factory.mktemp("ds") / "d"
    shutil.copytree(tiny_dataset, root)
    COUNTS["damaged dataset"] += 1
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
@settings(max_examples=examples(16, 400))
def test_any_rosbag2_metadata_is_read_or_refused_in_one_line(tmp_path_factory, bag, data):
    """Random documents and mutations of a real ``metadata.yaml``: the recording ingests, or the
    answer is one line naming the directory or a file in it; nothing is published otherwise."""
    src, meta = bag
    COUNTS["metadata.yaml"] += 1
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


# -- every other document kind: the reader returns, or refuses in one line naming the file ----------
def _bomb() -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    return "\n".join(lines) + "\nname: *a8\n"


def _hostile(valid: dict, yaml_text: bool) -> st.SearchStrategy:
    """Texts Python's readers get wrong: a key twice, an alias bomb or a document holding itself,
    nesting 10 000 deep, a 5000-digit number, the valid text with bytes that are not UTF-8."""
    text = _text(valid) if yaml_text else json.dumps(valid)
    key = next(iter(valid))
    twice = (f"{key}: 1\n" + text) if yaml_text else ('{"%s": 1, ' % key) + text[1:]
    fixed = [twice, _bomb(), "&a [*a]", "[" * 10_000, "1" * 5000, "a: 2020-13-01\n", "{" + '"a": ' * 3000]

    @st.composite
    def hostile(draw):
        if draw(st.booleans()):
            return draw(st.sampled_from(fixed)).encode()
        raw = bytearray(text.encode())
        at = draw(st.integers(0, len(raw)))
        return bytes(raw[:at]) + draw(st.sampled_from([b"\xff", b"\xc3\x28", b"\x00", b"\xed\xa0\x80"])) + bytes(raw[at:])
    return hostile()


def _contents(valid: dict, yaml_text: bool) -> st.SearchStrategy:
    """The bytes of a document: random, a mutation of ``valid``, random bytes, ``valid`` truncated
    or with bits flipped, or hostile (:func:`_hostile`)."""
    dump = _text if yaml_text else (lambda d: json.dumps(d, default=str))
    base = dump(valid).encode()

    @st.composite
    def damaged(draw):
        buf = bytearray(base)
        if draw(st.booleans()):
            return bytes(buf[:draw(st.integers(0, len(buf)))])
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(buf) - 1))
            buf[i] ^= 1 << draw(st.integers(0, 7))
        return bytes(buf)
    return st.one_of(documents.map(lambda d: dump(d).encode()), _mutations(valid).map(lambda d: dump(d).encode()),
                     st.binary(max_size=64), damaged(), _hostile(valid, yaml_text))


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory, tiny_dataset):
    """Copies of what the readers read: the tiny dataset, the shipped model and its export."""
    root = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(tiny_dataset, root / "ds")
    shutil.copytree(ROOT / "models" / "bc-force-all", root / "model", ignore=shutil.ignore_patterns("export"))
    shutil.copytree(ROOT / "models" / "bc-force-all" / "export", root / "export")
    (root / "catalogue" / "fuzz").mkdir(parents=True)
    originals = {p: p.read_bytes() for p in (root / "ds" / "meta" / "info.json", root / "ds" / "meta" / "stats.json",
                                             root / "ds" / "meta" / "vicdata.json", root / "model" / "config.json",
                                             root / "export" / "policy.json")}
    return _Quiet((root, originals))


class _Quiet(tuple):
    """A fixture value that does not print its (large) contents in a falsifying example."""

    def __repr__(self) -> str:
        return "fuzz_dir"


def _read_dataset(root: Path):
    from vicdata.data.info import describe

    ds = load_dataset(root, "all")
    ds.stats
    describe(root)
    validate(root, deep=False)


def _read_model(directory: Path):
    from vicdata.evaluation.run import model_label
    from vicdata.policies.student import Student

    model_label(directory)
    Student.from_pretrained(directory)


def _read_export(directory: Path):
    from vicdata.policies.exported import ExportPolicy

    ExportPolicy("onnx", directory)


def _read_plan(path: Path):
    from vicdata.generate import _recorded

    assert isinstance(_recorded(path, False, "plan of an interrupted run"), dict)


def _read_sim(path: Path):
    from vicdata import documents as docs
    from vicdata.config import ConfigError, SimConfig

    data, source = docs.load_option(str(path), "--sim", ConfigError)
    SimConfig.from_dict(data if data is not None else {}, source)


def _read_recipe(path: Path):
    from vicdata.generate import read_recipe

    read_recipe(path.parent.name)


def _read_pipeline(path: Path):
    from vicdata.features.pipeline import FeaturePipeline

    FeaturePipeline.from_arg(str(path))


def _valid(kind: str, root: Path) -> dict:
    from vicdata.config import SimConfig
    from vicdata.features import catalogue
    from vicdata.features.contact import tool_params
    from vicdata.config import VehicleConfig

    if kind in READERS_IN:
        return json.loads((root / READERS_IN[kind]).read_text())
    if kind == "plan.json":
        return {"vicdata_version": "0.1.0", "generate": {"surfaces": "train-flat", "episodes": 5, "seed": 7}}
    if kind == "--sim":
        return SimConfig().to_dict()
    if kind == "recipe.yaml":
        return yaml.safe_load((ROOT / "datasets" / "train-flat" / "recipe.yaml").read_text())
    return {**catalogue.feature_set("paper6"), "contact": tool_params(VehicleConfig())}


READERS_IN = {"info.json": "ds/meta/info.json", "stats.json": "ds/meta/stats.json",
              "vicdata.json": "ds/meta/vicdata.json", "config.json": "model/config.json",
              "policy.json": "export/policy.json"}
"""Documents read in place (inside a dataset, model or export): where each is."""
KINDS = {  # kind: (reader of the path written, YAML?, examples in make test, in make fuzz, name in errors)
    "info.json": (lambda p: _read_dataset(p.parent.parent), False, 8, 600, "ds"),
    "stats.json": (lambda p: _read_dataset(p.parent.parent), False, 8, 600, "ds"),
    "vicdata.json": (lambda p: _read_dataset(p.parent.parent), False, 8, 600, "ds"),
    "config.json": (lambda p: _read_model(p.parent), False, 10, 1500, "config.json"),
    "policy.json": (lambda p: _read_export(p.parent), False, 20, 5000, "export"),
    "plan.json": (_read_plan, False, 30, 12000, "plan.json"),
    "--sim": (_read_sim, True, 30, 5000, "sim.yaml"),
    "recipe.yaml": (_read_recipe, True, 30, 9000, "recipe.yaml"),
    "pipeline spec": (_read_pipeline, True, 30, 8000, "pipe.yaml"),
}
FILES = {"plan.json": "plan.json", "--sim": "sim.yaml", "recipe.yaml": "catalogue/fuzz/recipe.yaml",
         "pipeline spec": "pipe.yaml"}


def _fuzz_reader(kind: str, fuzz_dir, data) -> None:
    root, originals = fuzz_dir
    read, yaml_text, _, _, name = KINDS[kind]
    path = root / (READERS_IN.get(kind) or FILES[kind])
    content = data.draw(_contents(_valid(kind, root), yaml_text), label="content")
    COUNTS[kind] += 1
    path.write_bytes(content)
    t0 = time.perf_counter()
    try:
        read(path)
    except VicdataError as exc:
        _one_line_naming(exc, name)
    finally:
        if path in originals:
            path.write_bytes(originals[path])         # the next example damages the valid file again
    assert time.perf_counter() - t0 < 10.0, "a reader took more than 10 s"


def _reader_test(kind: str):
    normal, fuzz = KINDS[kind][2], KINDS[kind][3]

    @given(data=st.data())
    @settings(max_examples=examples(normal, fuzz))
    def test(fuzz_dir, monkeypatch, data):
        monkeypatch.setenv("VICDATA_CATALOGUE", str(fuzz_dir[0] / "catalogue"))
        _fuzz_reader(kind, fuzz_dir, data)
    test.__doc__ = f"Any {kind}: read, or refused in one line naming the file."
    return test


test_any_info_json = _reader_test("info.json")
test_any_stats_json = _reader_test("stats.json")
test_any_vicdata_json = _reader_test("vicdata.json")
test_any_model_config = _reader_test("config.json")
test_any_export_policy_json = _reader_test("policy.json")
test_any_plan_json = _reader_test("plan.json")
test_any_sim_overrides = _reader_test("--sim")
test_any_recipe = _reader_test("recipe.yaml")
test_any_pipeline_spec = _reader_test("pipeline spec")


@pytest.fixture(scope="module", autouse=True)
def _report_counts(request):
    """How many examples each reader got, written to the terminal at the end of the module."""
    yield
    total = sum(COUNTS.values())
    rows = ", ".join(f"{k} {v}" for k, v in sorted(COUNTS.items()))
    line = f"fuzz examples ({'make fuzz' if FUZZ else 'make test'}): {total} in all: {rows}"
    capture = request.config.pluginmanager.get_plugin("capturemanager")
    if capture is None:
        print(line, file=sys.__stderr__)
        return
    with capture.global_and_fixture_disabled():          # past pytest's capture, to the terminal
        print(f"\n{line}", flush=True)
