"""Command options generated from config dataclasses: each setting is declared once, as a field.

:func:`from_config` turns every field of a config dataclass into one option (``--field-name``,
the field's default, the first sentence of the field's docstring as help) and calls the command
with the config built from them; the config's own checks (``__post_init__``) refuse bad values,
so the command line, the Python API and the study say the same thing.
"""
from __future__ import annotations

import ast
import dataclasses
import errno
import functools
import inspect
import re
import textwrap
import types
import typing
from pathlib import Path
from typing import Any, Callable

import typer

from vicdata import documents
from vicdata.config import ConfigError, describe_range, in_range
from vicdata.errors import VicdataError

USER_ERRORS = (VicdataError, FileExistsError, FileNotFoundError, NotADirectoryError, PermissionError)

EXECUTOR_HELP = "local (processes on this machine) | ray (tasks on a Ray cluster; every node needs this vicdata install)"
RAY_ADDRESS_HELP = "Ray cluster address for --executor ray (default $RAY_ADDRESS, else a local Ray instance of --workers CPUs)"


def disk_full(exc: BaseException) -> bool:
    return getattr(exc, "errno", None) == errno.ENOSPC or "No space left on device" in str(exc)


def user_errors(fn):
    """Report expected errors as one line on stderr and exit 2, without a traceback; a full disk
    (wherever it happened: this process, a worker) is said to be one."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except (*USER_ERRORS, OSError) as exc:
            if disk_full(exc):
                where = f" writing {exc.filename}" if getattr(exc, "filename", None) else ""
                typer.echo(f"error: the disk is full{where}; nothing was published: free space, then run the "
                           "same command again (generate: with --resume, which keeps the finished episodes)", err=True)
                raise typer.Exit(2)
            if not isinstance(exc, USER_ERRORS):
                raise
            typer.echo(f"error: {os_error_line(exc) if isinstance(exc, OSError) else exc}", err=True)
            raise typer.Exit(2)
    return wrapper


def os_error_line(exc: OSError) -> str:
    """An operating-system error as a line naming its file (not ``[Errno 20] ...``); a path that
    goes through a regular file names that file."""
    if not exc.filename:
        return exc.strerror or str(exc)
    if isinstance(exc, NotADirectoryError):
        through = next((p for p in Path(exc.filename).parents if p.is_file()), None)
        if through is not None:
            return f"{through}: is a file, not a directory: nothing can be read or written under it"
    return f"{exc.filename}: {(exc.strerror or str(exc)).lower()}"


@functools.cache
def field_docs(cls: type) -> dict[str, str]:
    """The docstring under each field of a dataclass (its attribute docstring), by field name."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__[:-1]):
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(klass)))
        except (OSError, TypeError):
            continue
        body = tree.body[0].body
        for node, after in zip(body, body[1:] + [None]):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(after, ast.Expr)
                    and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)):
                docs[node.target.id] = " ".join(after.value.value.split())
    return docs


def _first_sentence(text: str) -> str:
    """The docstring's first sentence, without reST markup."""
    text = re.sub(r":\w+:`([^`]*)`", r"\1", text).replace("``", "")
    match = re.search(r"(?<!e\.g)(?<!i\.e)\.\s+(?=[A-Z(])", text)
    return text[: match.start() + 1] if match else text


@dataclasses.dataclass(frozen=True)
class Setting:
    """How one config field appears on the command line."""

    field: str
    """The field's name; ``section.name`` for a field of a nested config (``ppo.learning_rate``)."""
    option: str
    kind: str
    """``value`` (typer converts), ``list`` (a separated list), ``repeat`` (a repeatable option),
    ``document`` (inline JSON or a YAML/JSON file), ``optional`` (a number or ``none``) or ``flag``."""
    type: Any
    default: Any
    """The field's default (``dataclasses.MISSING``: required)."""
    owner: type
    """The dataclass that declares the field (its docstring is the help)."""
    separator: str = ","
    rule: str | None = None
    """The field's range (``owner.ranges``; every item of a list)."""

    @property
    def name(self) -> str:
        """The Python parameter name."""
        return self.field.replace(".", "__")

    def parse(self, raw: Any) -> Any:
        """The field's value from what the option received."""
        if raw is None or self.kind in ("value", "flag"):
            return raw
        if self.kind == "document":
            data, source = documents.load_option(raw, self.option, ConfigError)
            return data if data is not None else {}
        if self.kind == "repeat":
            return tuple(v for v in raw if v.strip())
        if self.kind == "optional":
            if str(raw).strip().lower() in ("none", "null"):
                return None
            try:
                return _bare(self.type)(raw)
            except ValueError:
                raise ConfigError(f"{self.option} {raw!r}: expected {documents.describe(self.type)} "
                                  "(none: off)") from None
        item = _item_type(self.type)
        text = str(raw).strip()
        if text.lower() in ("none", "null") and _optional(self.type):
            return None
        parts = [p.strip() for p in text.split(self.separator) if p.strip()]
        try:
            return tuple(item(p) for p in parts)
        except ValueError:
            raise ConfigError(f"{self.option} {raw!r}: expected {documents.describe(self.type)} separated by "
                              f"{self.separator!r}, e.g. {self.example()}") from None

    def show(self, value: Any) -> Any:
        """A field value as the option's default."""
        if self.kind == "list" and value is not None:
            return self.separator.join(str(v) for v in value)
        if self.kind == "repeat":
            return list(value) if value else None
        if self.kind == "document":
            return None
        return value

    def example(self) -> str:
        item = _item_type(self.type)
        return self.separator.join({int: ["32", "32"], float: ["0.8", "0.5"]}.get(item, ["a", "b"]))


def _optional(tp) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType) and type(None) in typing.get_args(tp)


def _bare(tp):
    if _optional(tp):
        return next(a for a in typing.get_args(tp) if a is not type(None))
    return tp


def _item_type(tp):
    args = typing.get_args(_bare(tp))
    return args[0] if args and args[0] in (int, float, str) else str


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def settings_of(cls: type, rename: dict[str, str] | None = None, repeat: tuple[str, ...] = (),
                separators: dict[str, str] | None = None, skip: tuple[str, ...] = (),
                prefix: str = "", defaults: Any = None) -> list[Setting]:
    """One :class:`Setting` per init field of ``cls`` (minus ``skip``); a field that is itself a
    config dataclass (``FinetuneConfig.ppo``) gives one per field of it, with the defaults of the
    outer field's default."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        key = prefix + f.name
        if not f.init or key in skip:
            continue
        tp = hints[f.name]
        bare = _bare(tp)
        default = getattr(defaults, f.name) if defaults is not None else _default(f)
        if dataclasses.is_dataclass(bare):
            out += settings_of(bare, rename, repeat, separators, skip, prefix=f"{key}.",
                               defaults=default if default is not dataclasses.MISSING else None)
            continue
        option = (rename or {}).get(key, "--" + f.name.replace("_", "-"))
        if bare is bool:
            kind = "flag"
        elif bare in (int, float) and _optional(tp) and default is not None:
            kind = "optional"                          # a number, or none
        elif bare in (int, float, str, Path):
            kind = "value"
        elif key in repeat:
            kind = "repeat"
        elif bare is dict or typing.get_origin(bare) is dict:
            kind = "document"
        elif bare is tuple or typing.get_origin(bare) is tuple:
            kind = "list"
        else:
            raise TypeError(f"{cls.__name__}.{f.name}: no command-line form for {tp!r}")
        out.append(Setting(key, option, kind, tp, default, cls, (separators or {}).get(key, ","),
                           getattr(cls, "ranges", {}).get(f.name)))
    return out


def _help(s: Setting, extra: dict[str, str]) -> str:
    text = extra.get(s.field) or _first_sentence(field_docs(s.owner).get(s.field.rpartition(".")[2], ""))
    if s.kind == "list":
        text += f" (separated by {s.separator!r})"
    if s.kind == "repeat":
        text += " (repeatable)"
    if s.kind == "document":
        text += " (inline JSON or a YAML/JSON file)"
    if s.kind == "optional":
        text += " (none: off)"
    if s.rule:
        text += f" (range: {s.rule})"
    return text.strip()


def _parameter(s: Setting, help: dict[str, str], optional: bool):
    required = s.default is dataclasses.MISSING and not optional
    shown = None if s.default is dataclasses.MISSING else s.show(s.default)
    names = [s.option if s.kind != "flag" else f"{s.option}/--no-{s.option[2:]}"]
    annotation = {"flag": bool, "repeat": list[str]}.get(s.kind)
    if annotation is None:
        bare = _bare(s.type)
        annotation = bare if s.kind == "value" else str
    option = typer.Option(... if required else shown, *names, help=_help(s, help), show_default=s.kind != "document")
    return inspect.Parameter(s.name, inspect.Parameter.KEYWORD_ONLY, default=option,
                             annotation=annotation if not (shown is None and s.kind == "value") else annotation | None)


def _assemble(cls: type, values: dict[str, Any], defaults: Any = None) -> dict[str, Any]:
    """The keyword arguments of ``cls`` from dotted field values (nested configs built)."""
    out = {}
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        bare = _bare(hints[f.name])
        if dataclasses.is_dataclass(bare):
            inner = {k.partition(".")[2]: v for k, v in values.items() if k.startswith(f.name + ".")}
            if inner:
                out[f.name] = bare(**_assemble(bare, inner))
        elif f.name in values:
            out[f.name] = values[f.name]
    return out


def _with_option(message: str, settings: list[Setting]) -> str:
    """A config's message names ``--field-name``; where the command calls it otherwise, say that."""
    for s in settings:
        plain = "--" + s.field.rpartition(".")[2].replace("_", "-")
        if s.option != plain and message.startswith(plain + " "):
            return s.option + message[len(plain):]
    return message


def from_config(cls: type, *, rename: dict[str, str] | None = None, repeat: tuple[str, ...] = (),
                separators: dict[str, str] | None = None, skip: tuple[str, ...] = (),
                help: dict[str, str] | None = None, partial: bool = False) -> Callable:
    """Decorate ``body(config, **own_options)``: the command gets one option per field of ``cls``
    (``rename`` keeps an established option name; ``repeat``: tuple fields given as a repeatable
    option; ``separators``: a list's separator other than ','; ``skip``: fields the command sets
    itself) before the body's own options. ``partial``: required fields become optional and the
    body receives the field values as a dict (it completes them, e.g. from a recipe)."""
    settings = settings_of(cls, rename, repeat, separators, skip)
    help = help or {}

    def decorate(body: Callable) -> Callable:
        hints = typing.get_type_hints(body)
        own = [p.replace(annotation=hints.get(name, p.annotation))
               for name, p in list(inspect.signature(body).parameters.items())[1:]]     # after the config
        params = [_parameter(s, help, partial) for s in settings]
        taken = {p.name for p in params}
        clash = [p.name for p in own if p.name in taken]
        if clash:
            raise TypeError(f"{body.__name__}: option {clash[0]!r} is also a field of {cls.__name__}")

        @functools.wraps(body)
        def command(**values):
            fields = {}
            for s in settings:
                raw = values.pop(s.name)
                # a document option left out keeps the field's default (a mapping is not shown as a default)
                fields[s.field] = s.default if raw is None and s.kind == "document" else s.parse(raw)
            fields = _assemble(cls, fields)
            if partial:
                return body(fields, **values)
            try:
                config = cls(**fields)
            except ConfigError as exc:
                raise ConfigError(_with_option(str(exc), settings)) from None
            return body(config, **values)

        del command.__wrapped__
        command.__signature__ = inspect.Signature([p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in params + own])
        command.__annotations__ = {p.name: p.annotation for p in params + own}
        command.config_class = cls
        command.settings = {s.field: s for s in settings}
        command.skipped = skip
        return user_errors(command)

    return decorate


OVERWRITE_HELP = ("replace the output of this kind that vicdata wrote at --out before (anything else there is "
                  "refused, never deleted)")
"""The help of every command's ``--overwrite`` (:mod:`vicdata.outputs`)."""
EPISODE_INDEX = "[0, 1000000000]"
DURATION = "(0, 3600]"
"""An episode's length [s], as the configs' ``duration_s``."""


def episode_list(text: str | None) -> list[int] | None:
    """``--episodes 0,3`` -> [0, 3]; None: all."""
    try:
        out = None if text is None else [int(e) for e in text.split(",") if e.strip()]
    except ValueError:
        raise ConfigError(f"--episodes {text!r}: expected comma-separated integers like 0,3") from None
    bad = [e for e in out or () if not in_range(e, EPISODE_INDEX)]
    if bad:
        raise ConfigError(f"--episodes {text!r}: episode indices must be {describe_range(EPISODE_INDEX)}")
    return out


def number(default: Any, rule: str, help: str, *names: str):
    """A numeric option of a command's own (not a config field) with its range, checked when parsed."""
    def check(value):
        if value is not None and not in_range(value, rule):
            raise typer.BadParameter(f"{value}: must be {describe_range(rule)}")
        return value
    return typer.Option(default, *names, help=f"{help} (range: {rule})", callback=check)
