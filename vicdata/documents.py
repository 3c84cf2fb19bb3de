"""The one strict reader of every document a user can touch: what users write (simulation
overrides ``--sim``, catalogue recipes, feature-pipeline specs and feature sets, the ingest
mapping, surface specs) and what vicdata or another tool wrote but a user may have edited,
damaged or brought from elsewhere (a dataset's ``meta/info.json``, ``meta/stats.json`` and
``meta/vicdata.json``, a generate run's ``plan.json``, a model's ``config.json``, an export's
``policy.json``, a study's stage records, rosbag2's ``metadata.yaml``).

``load`` / ``parse`` / ``parse_all`` / ``load_option`` turn a YAML (or JSON) file or text into
data; ``load_json`` / ``parse_json`` do the same for documents only JSON is written to (through
:mod:`json`: fast on large machine-written files); ``load_mapping`` is either of them that also
wants a mapping at the top level. ``from_dict`` builds a (frozen) dataclass from that data and
refuses unknown keys, missing required keys and values of the wrong type. Every message is one
line that names the document and the key path, e.g. ``datasets/x/recipe.yaml: generate: unknown
key 'episdoes' (expected one of [...])`` or ``--sim: task.duration_s: expected a number, got
'abc'``. Each function raises the error class it is given, so every domain keeps its own
(``ConfigError``, ``SurfaceError``, ...).

What every reader refuses, in one line naming the file: a file that cannot be read (missing, a
directory, a path through a regular file), text that is not UTF-8, a syntax error (with its line
and column), a value Python cannot hold (a 5000-digit integer, a date like ``2020-13-01``),
nesting too deep to read, and a key given twice in one mapping (``duplicate key 'x'`` with the
line of the second and of the first: in YAML and JSON alike, where Python's readers let the last
one win silently).

YAML aliases (``&name`` ... ``*name``) stay allowed, since a user may share a block within a
file, but bounded: a document whose aliases would expand it by more than :data:`ALIAS_LIMIT`
values (a "billion laughs" bomb, a few hundred bytes that expand to billions of values and
hang whatever walks them) is refused while it is read, and so is an alias inside the node it
names (a document that contains itself). Both checks cost nothing on documents without an
anchor.

Field types understood: nested dataclasses, ``bool``, ``int``, ``float`` (an integer is accepted
and converted), ``str``, ``Literal[...]``, ``tuple[X, ...]`` / ``tuple[X, Y]`` (from lists),
``list[X]``, ``dict`` (any mapping, kept as it is), ``X | None`` and other unions (the first
member that accepts the value wins) and ``Any``. What a domain means beyond that (ranges,
kind-specific keys, cross-field rules) it checks itself on the result.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import re
import types
import typing
from pathlib import Path
from typing import Any, Literal, Union

import yaml

from vicdata.errors import VicdataError


def at(source: str, path: str = "") -> str:
    """The location of a message: ``source: path``, or whichever of the two is not empty."""
    return ": ".join(p for p in (source, path) if p)


def child(path: str, key: str | int) -> str:
    """The path of ``key`` (a mapping key, or a list index if an int) below ``path``."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


ALIAS_LIMIT = 10_000
"""How many values the aliases of one YAML document may add to it when expanded (see the module
docstring): far more than any hand-written document shares, far fewer than a bomb."""

_MERGE = "tag:yaml.org,2002:merge"


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return []


def _check_aliases(node):
    """``node`` (a document's node graph), unless its aliases expand it by more than
    ``ALIAS_LIMIT`` values or one of them sits inside the node it names."""
    sizes: dict[int, int] = {}                # expanded size of each node, by id (each counted once)
    active: set[int] = set()
    stack = [(node, False)]
    while stack:
        n, finished = stack.pop()
        key = id(n)
        if finished:
            active.discard(key)
            sizes[key] = 1 + sum(sizes[id(c)] for c in _children(n))
            if sizes[key] - len(sizes) > ALIAS_LIMIT:          # already more than all the nodes read so far
                break
            continue
        if key in sizes:
            continue
        if key in active:
            raise yaml.composer.ComposerError(None, None, "an alias refers to a node that contains it "
                                              "(a document that holds itself)", n.start_mark)
        active.add(key)
        stack.append((n, True))
        stack.extend((c, False) for c in _children(n))
    if sizes[key] - len(sizes) > ALIAS_LIMIT:
        raise yaml.composer.ComposerError(None, None, f"aliases expand this node by more than {ALIAS_LIMIT} values "
                                          "(an alias bomb?)", n.start_mark)
    return node


class _Strict:
    """What the loaders add to PyYAML's safe ones: a key given twice in one mapping is an error
    (PyYAML keeps the last), and aliases are bounded (see the module docstring)."""

    def __init__(self, stream):
        self._anchors = not isinstance(stream, str) or "&" in stream      # no '&': no anchor, no alias
        super().__init__(stream)

    def get_single_node(self):
        node = super().get_single_node()
        return _check_aliases(node) if node is not None and self._anchors else node

    def get_node(self):
        node = super().get_node()
        return _check_aliases(node) if node is not None and self._anchors else node

    def construct_mapping(self, node, deep=False):
        pairs = list(node.value) if isinstance(node, yaml.MappingNode) else []
        mapping = super().construct_mapping(node, deep=deep)
        if len(mapping) != len(pairs):        # fewer keys than pairs: a key twice, or a merge (<<)
            seen = {}
            for key_node, _ in pairs:
                if key_node.tag == _MERGE:
                    continue
                key = self.construct_object(key_node, deep=deep)        # already built: from the cache
                first = seen.setdefault(key, key_node.start_mark)
                if first is not key_node.start_mark:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r} (first on line {first.line + 1})", key_node.start_mark)
        return mapping


class _Loader(_Strict, yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2's floats: ``1e-10`` and ``2E3`` are numbers (YAML 1.1,
    PyYAML's default, wants a dot and a signed exponent, and reads them as strings), as they are
    in the JSON documents users write; strict (:class:`_Strict`)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


class _MachineLoader(_Strict, getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """libyaml's safe loader (where PyYAML has it), strict as :class:`_Loader` is."""


MACHINE_LOADER = _MachineLoader
"""libyaml's safe loader where PyYAML has it, for documents tools write (rosbag2's
``metadata.yaml``): 8x faster than ``_Loader``, with YAML 1.1's floats, which such writers emit;
as strict about keys and aliases."""

_READER_ERRORS = (yaml.YAMLError, ValueError, OverflowError, RecursionError)
"""What reading a document may raise: syntax errors, values Python cannot hold (a date like
2020-13-01, an integer of more than 4300 digits) and nesting too deep for the reader."""


def _safe_load(text: str, loader_type=_Loader):
    """One document through ``loader_type`` (a safe loader: no Python tags, no code); a stream
    of several is an error, as in ``yaml.safe_load``."""
    loader = loader_type(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def _safe_load_all(text: str) -> list:
    """Every document of a stream through ``_Loader`` (a ``SafeLoader``)."""
    loader = _Loader(text)
    try:
        out = []
        while loader.check_data():
            out.append(loader.get_data())
        return out
    finally:
        loader.dispose()


def _first_line(exc: Exception) -> str:
    """One line of a reader's error; for YAML the problem and where it is (line and column, from 1)."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        mark = exc.problem_mark
        what = exc.problem or exc.context or "malformed"
        context = f" ({exc.context})" if exc.context and exc.problem else ""
        return f"line {mark.line + 1}, column {mark.column + 1}: {what}{context}"
    if isinstance(exc, json.JSONDecodeError):
        return f"line {exc.lineno}, column {exc.colno}: {exc.msg}"
    if isinstance(exc, RecursionError):
        return "nested too deeply"
    return str(exc).splitlines()[0] if str(exc).strip() else type(exc).__name__


def parse(text: str, source: str, error: type[VicdataError] = VicdataError, loader=_Loader) -> Any:
    """The data of one YAML (or JSON) document in ``text``; ``source`` names it in errors."""
    try:
        return _safe_load(text, loader)
    except _READER_ERRORS as exc:
        raise error(f"{source}: not valid YAML/JSON: {_first_line(exc)}") from None


def parse_all(text: str, source: str, error: type[VicdataError] = VicdataError) -> list:
    """The data of every non-empty document of a YAML stream (documents split by ``---``)."""
    try:
        return [d for d in _safe_load_all(text) if d is not None]
    except _READER_ERRORS as exc:
        raise error(f"{source}: not valid YAML/JSON: {_first_line(exc)}") from None


def read_text(path: str | Path, error: type[VicdataError] = VicdataError, what: str = "document") -> str:
    """The text of the file ``path``; a file that cannot be read is a one-line ``error``."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or _first_line(exc)})") from None
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset {exc.start}), expected "
                    f"a {what} in UTF-8") from None


def load(path: str | Path, error: type[VicdataError] = VicdataError, what: str = "document",
         loader=_Loader) -> Any:
    """The data of the YAML/JSON file ``path`` (``what`` it holds, for the message if unreadable;
    ``loader``: ``MACHINE_LOADER`` for documents tools write)."""
    return parse(read_text(path, error, what), str(path), error, loader)


class _DuplicateKey(ValueError):
    def __init__(self, key: str):
        super().__init__(key)
        self.key = key


def _unique_pairs(pairs: list) -> dict:
    """``object_pairs_hook`` of the JSON reader: a mapping, unless a key is given twice."""
    out = dict(pairs)
    if len(out) != len(pairs):
        seen = set()
        for key, _ in pairs:
            if key in seen:
                raise _DuplicateKey(key)
            seen.add(key)
    return out


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[{}\[\],:]')


def _duplicate_lines(text: str) -> tuple[str, int, int] | None:
    """(key, its line, the line of its first occurrence) of the first key a JSON text gives
    twice in one object (lines from 1); only run once the reader found one."""
    stack: list = []                          # per open object [keys -> line, expecting a key]; None: array
    for m in _JSON_TOKEN.finditer(text):
        tok = m.group()
        top = stack[-1] if stack else None
        if tok == "{":
            stack.append([{}, True])
        elif tok == "[":
            stack.append(None)
        elif tok in "}]":
            if stack:
                stack.pop()
        elif tok in ",:":
            if top is not None:
                top[1] = tok == ","
        elif top is not None and top[1]:
            key, line = json.loads(tok), text.count("\n", 0, m.start()) + 1
            if key in top[0]:
                return key, line, top[0][key]
            top[0][key] = line
    return None


def parse_json(text: str, source: str, error: type[VicdataError] = VicdataError) -> Any:
    """The data of the JSON document in ``text`` (through :mod:`json`; a key twice in one object
    is refused); ``source`` names it in errors."""
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs)
    except _DuplicateKey as exc:
        where = _duplicate_lines(text)
        if where is None:
            raise error(f"{source}: not valid JSON: duplicate key {exc.key!r}") from None
        key, line, first = where
        raise error(f"{source}: not valid JSON: line {line}: duplicate key {key!r} (first on line {first})") from None
    except (ValueError, RecursionError) as exc:         # JSONDecodeError, a 5000-digit integer, deep nesting
        raise error(f"{source}: not valid JSON: {_first_line(exc)}") from None


def load_json(path: str | Path, error: type[VicdataError] = VicdataError, what: str = "document") -> Any:
    """The data of the JSON file ``path`` (``what`` it holds, for the message if unreadable)."""
    return parse_json(read_text(path, error, what), str(path), error)


def kind(data: Any) -> str:
    """What a document's value is, for a message: ``a list``, ``the number 3``, ``null``."""
    if data is None:
        return "null"
    if isinstance(data, bool):
        return f"{str(data).lower()}"
    if isinstance(data, (int, float)):
        return f"the number {data!r}"
    if isinstance(data, str):
        return f"the string {data[:40]!r}"
    return {list: "a list", dict: "a mapping"}.get(type(data), f"a {type(data).__name__}")


def load_mapping(path: str | Path, error: type[VicdataError] = VicdataError, what: str = "document",
                 yaml_text: bool = False) -> dict:
    """``load_json`` (or with ``yaml_text``, ``load``) of a document whose top level must be a
    mapping; anything else (a list, a bare number) is a one-line ``error`` naming the file."""
    data = load(path, error, what) if yaml_text else load_json(path, error, what)
    if not isinstance(data, dict):
        raise error(f"{path}: expected a mapping ({what}) at the top level, got {kind(data)}")
    return data


def load_option(text: str, option: str, error: type[VicdataError] = VicdataError) -> tuple[Any, str]:
    """An option's value that is the path of a YAML/JSON file or inline JSON: its data and the
    source to name in errors (the file, or the option)."""
    path = Path(text)
    if path.is_file():
        return parse(read_text(path, error, f"{option} document"), str(path), error), str(path)
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs), option
    except _DuplicateKey as exc:
        raise error(f"{option}: inline JSON gives the key {exc.key!r} twice") from None
    except (ValueError, RecursionError) as exc:
        raise error(f"{option}: neither a readable YAML/JSON file nor inline JSON ({_first_line(exc)})") from None


def from_dict(cls: type, data: Any, source: str = "", path: str = "",
              error: type[VicdataError] = VicdataError):
    """``cls(**data)`` for the dataclass ``cls``, nested values converted to their field types
    and every key and value checked; ``source`` (the file) and ``path`` (where ``data`` sits in
    it) name the place of a wrong one."""
    return _value(cls, data, source, path, error)


@functools.cache
def _fields(cls: type) -> tuple[dict[str, Any], set[str]]:
    """The field types of a dataclass and the names of its required fields."""
    hints = typing.get_type_hints(cls)
    fields = [f for f in dataclasses.fields(cls) if f.init]
    required = {f.name for f in fields
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    return {f.name: hints[f.name] for f in fields}, required


def _dataclass(cls: type, data: Any, source: str, path: str, error):
    if not isinstance(data, dict):
        raise error(f"{at(source, path)}: expected a mapping, got {data!r}")
    types_, required = _fields(cls)
    unknown = sorted(set(data) - set(types_), key=str)
    if unknown:
        raise error(f"{at(source, path)}: unknown key {unknown[0]!r} (expected one of {sorted(types_)})")
    missing = sorted(required - set(data))
    if missing:
        raise error(f"{at(source, path)}: missing key {missing[0]!r}")
    return cls(**{k: _value(types_[k], v, source, child(path, k), error) for k, v in data.items()})


_NAMES = {bool: "true/false", int: "an integer", float: "a number", str: "a string", dict: "a mapping",
          list: "a list"}
_PLURALS = {int: "integers", float: "numbers", str: "strings"}


def describe(tp: Any) -> str:
    """What a value of type ``tp`` looks like in a document (``a list of 3 numbers``)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp in _NAMES or origin in _NAMES:
        return _NAMES.get(tp) or _NAMES[origin]
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    if origin is Literal:
        return f"one of {list(args)}"
    if origin in (Union, types.UnionType):
        arms = [a for a in args if not (a is int and float in args)]      # int | float: a number
        return " or ".join("null" if a is type(None) else describe(a) for a in arms)
    if origin is tuple:
        item = args[0] if args else Any
        count = "" if len(args) == 2 and args[1] is Ellipsis else f"{len(args)} "
        return f"a list of {count}{_PLURALS.get(item, 'items')}"
    return "any value"


def _value(tp: Any, value: Any, source: str, path: str, error):
    """``value`` checked against (and converted to) the field type ``tp``."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)

    def wrong():
        return error(f"{at(source, path)}: expected {describe(tp)}, got {value!r}")

    if tp is Any:
        return value
    if dataclasses.is_dataclass(tp):
        return _dataclass(tp, value, source, path, error)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        arms = [a for a in args if a is not type(None)]
        if len(arms) == 1:                       # X | None: X's own message, naming the inner key
            return _value(arms[0], value, source, path, error)
        for arm in arms:
            try:
                return _value(arm, value, source, path, error)
            except error:
                pass
        raise wrong()
    if origin is Literal:
        if any(type(value) is type(c) and value == c for c in args):
            return value
        raise wrong()
    if tp is bool or tp is str:
        if not isinstance(value, tp):
            raise wrong()
        return value
    if tp is int or tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float) if tp is float else int):
            raise wrong()
        return tp(value)
    if tp is dict or origin is dict:
        if not isinstance(value, dict):
            raise wrong()
        if not args:
            return value
        return {k: _value(args[1], v, source, child(path, k), error) for k, v in value.items()}
    if tp is list or origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise wrong()
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):      # tuple[X, Y]: fixed length
            if len(value) != len(args):
                raise wrong()
            items = args
        else:
            items = [args[0] if args else Any] * len(value)
        out = [_value(a, v, source, child(path, i), error) for i, (a, v) in enumerate(zip(items, value))]
        return tuple(out) if origin is tuple else out
    raise TypeError(f"vicdata.documents: no reader for the field type {tp!r} ({at(source, path)})")


def to_data(obj: Any) -> Any:
    """A dataclass as plain data: dicts, and lists for tuples (as ``from_dict`` reads it back)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_data(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_data(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_data(v) for k, v in obj.items()}
    return obj
