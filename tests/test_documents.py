"""The one strict document reader (vicdata.documents) that configs, recipes, pipeline specs, the
ingest mapping and surface specs go through."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import pytest

from vicdata import documents
from vicdata.errors import VicdataError


class MyError(VicdataError):
    pass


@dataclass(frozen=True)
class Inner:
    gain: float = 1.0
    pair: tuple[float, float] = (0.0, 1.0)


@dataclass(frozen=True)
class Outer:
    name: str
    count: int = 1
    on: bool = True
    mode: Literal["a", "b"] = "a"
    note: str | None = None
    inner: Inner = field(default_factory=Inner)
    items: tuple[Inner, ...] = ()
    extra: dict = field(default_factory=dict)


def test_values_are_converted_to_their_field_types():
    out = documents.from_dict(Outer, {"name": "x", "inner": {"gain": 2, "pair": [1, 2]},
                                      "items": [{"gain": 3}], "note": None, "extra": {"k": [1]}})
    assert out == Outer(name="x", inner=Inner(2.0, (1.0, 2.0)), items=(Inner(3.0),), extra={"k": [1]})
    assert type(out.inner.gain) is float and type(out.inner.pair[0]) is float       # int accepted for float
    assert documents.to_data(out)["inner"] == {"gain": 2.0, "pair": [1.0, 2.0]}


@pytest.mark.parametrize("data, message", [
    ({"name": "x", "inner": {"gian": 2}}, "f.yaml: top.inner: unknown key 'gian' (expected one of ['gain', 'pair'])"),
    ({"count": 2}, "f.yaml: top: missing key 'name'"),
    ({"name": "x", "count": 1.5}, "f.yaml: top.count: expected an integer, got 1.5"),
    ({"name": "x", "count": True}, "f.yaml: top.count: expected an integer, got True"),
    ({"name": "x", "on": "yes"}, "f.yaml: top.on: expected true/false, got 'yes'"),
    ({"name": "x", "mode": "c"}, "f.yaml: top.mode: expected one of ['a', 'b'], got 'c'"),
    ({"name": "x", "note": 3}, "f.yaml: top.note: expected a string, got 3"),
    ({"name": "x", "inner": {"gain": "abc"}}, "f.yaml: top.inner.gain: expected a number, got 'abc'"),
    ({"name": "x", "inner": {"pair": [1]}}, "f.yaml: top.inner.pair: expected a list of 2 numbers, got [1]"),
    ({"name": "x", "items": [{}, {"gain": None}]}, "f.yaml: top.items[1].gain: expected a number, got None"),
    ({"name": "x", "inner": 3}, "f.yaml: top.inner: expected a mapping, got 3"),
    ({"name": "x", "extra": []}, "f.yaml: top.extra: expected a mapping, got []"),
])
def test_errors_name_the_file_and_key_path_in_the_callers_class(data, message):
    """Breaks if a wrong key or value passes, or its message loses the file or the key path."""
    with pytest.raises(MyError) as err:
        documents.from_dict(Outer, data, "f.yaml", "top", MyError)
    assert str(err.value) == message


def test_files_and_options(tmp_path):
    (tmp_path / "ok.yaml").write_text("a: 1\n")
    (tmp_path / "bad.yaml").write_text("a: [1\n")
    assert documents.load(tmp_path / "ok.yaml") == {"a": 1}
    with pytest.raises(MyError, match=r"bad.yaml: not valid YAML/JSON: "):
        documents.load(tmp_path / "bad.yaml", MyError)
    with pytest.raises(MyError, match=r"gone.yaml: cannot read recipe \("):
        documents.load(tmp_path / "gone.yaml", MyError, "recipe")
    assert documents.load_option(str(tmp_path / "ok.yaml"), "--sim") == ({"a": 1}, str(tmp_path / "ok.yaml"))
    assert documents.load_option('{"a": 2}', "--sim") == ({"a": 2}, "--sim")
    with pytest.raises(MyError, match="--sim: neither a readable YAML/JSON file nor inline JSON"):
        documents.load_option("{a", "--sim", MyError)
    assert documents.parse_all("a: 1\n---\n---\nb: 2\n", "s") == [{"a": 1}, {"b": 2}]


def test_numbers_are_read_as_json_writes_them(tmp_path):
    """YAML 1.1 (PyYAML's default) reads 1e-10 as a string; a JSON spec written by json.dump
    (or a user) must come back as the number it is, and strings that only look alike stay strings."""
    import json
    spec = {"floor": 1e-10, "big": 2e3, "neg": -3.5e-4, "int": 7, "text": "1e", "ver": "1.2.3"}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    assert documents.load(tmp_path / "spec.json") == spec
    assert documents.parse("a: 1E5\nb: .5\nc: 12\n", "s") == {"a": 1e5, "b": 0.5, "c": 12}
    assert documents.from_dict(Inner, documents.parse("gain: 2e-3", "s"), "s").gain == 2e-3
    # the reader stays a safe one: no Python tags, one document where one is expected
    with pytest.raises(MyError, match="could not determine a constructor for the tag"):
        documents.parse('!!python/object/apply:os.system ["echo x"]', "s", MyError)
    with pytest.raises(MyError, match="expected a single document"):
        documents.parse("a: 1\n---\nb: 2\n", "s", MyError)
