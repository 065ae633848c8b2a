"""TOML configuration into frozen dataclasses, rejecting unknown keys.

One loader serves every file a user passes in (GA configs, layouts, robot
models): :func:`build` walks a dataclass's fields, checks each value's type,
rejects keys the dataclass does not have ("partially to catch typos", as
neat-python puts it), and raises :class:`cga.errors.InputError` naming the file
and the dotted key.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

from cga.errors import InputError, last_line
from cga.files import read_text_file

__all__ = ["build", "load_toml", "parse_toml", "to_toml"]

T = TypeVar("T")


def load_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file, turning every failure into an :class:`InputError`."""
    return parse_toml(read_text_file(path), path)


def parse_toml(text: str, path: str | Path) -> dict[str, Any]:
    """Parse TOML ``text`` that came from ``path`` (named in every :class:`InputError`)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        line = ""
        if "(at line " in msg:
            line = "line " + msg.split("(at line ", 1)[1].split(",", 1)[0]
            msg = msg.split(" (at line", 1)[0]
        elif "(at end of document)" in msg:
            line = f"line {last_line(text)}"
            msg = msg.replace(" (at end of document)", "") + " at the end of the file"
        raise InputError(str(path), line, f"not valid TOML: {msg}") from None
    except RecursionError:
        raise InputError(str(path), "", "not valid TOML: nested too deeply") from None


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value: Any, tp: Any, path: str, key: str) -> Any:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        options = [arg for arg in args if arg is not type(None)]
        if len(options) == 1:  # an optional value: its own error, naming the nested key
            return _convert(value, options[0], path, key)
        errors = []
        for arg in options:
            try:
                return _convert(value, arg, path, key)
            except InputError as exc:
                errors.append(exc.message)
        raise InputError(path, f"key {key!r}", errors[0] if errors else "wrong type")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list):
            raise InputError(path, f"key {key!r}", f"expected a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], path, f"{key}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise InputError(path, f"key {key!r}", f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(_convert(v, a, path, f"{key}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise InputError(path, f"key {key!r}", f"expected a table, got {type(value).__name__}")
        return build(tp, value, path, prefix=key + ".")
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(path, f"key {key!r}", f"expected a number, got {type(value).__name__}")
        if not math.isfinite(value):
            raise InputError(path, f"key {key!r}", "expected a finite number")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(path, f"key {key!r}", f"expected an integer, got {type(value).__name__}")
        return value
    if tp is bool or tp is str:
        if not isinstance(value, tp):
            raise InputError(path, f"key {key!r}", f"expected {_type_name(tp)}, got {type(value).__name__}")
        return value
    raise TypeError(f"unsupported config type {tp!r}")  # pragma: no cover - programming error


def _where(prefix: str, fields: dict[str, dataclasses.Field[Any]], message: str) -> str:
    """The key a dataclass's own check names: its messages start with the field they
    are about (``success_radius must be positive``); else the table, or the whole file."""
    for word in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", message):
        if word in fields:
            return f"key {prefix + word!r}"
    return f"key {prefix.rstrip('.')!r}" if prefix else ""


def build(cls: type[T], data: dict[str, Any], path: str = "<config>", prefix: str = "") -> T:
    """Make ``cls`` (a frozen dataclass) from a mapping.

    Missing keys take the dataclass defaults (a key without one must be given);
    unknown keys and wrong types raise :class:`InputError`; so does the
    dataclass's own ``__post_init__`` check, which raises ``ValueError`` with a
    message that starts with the field it is about.  Errors name the user's
    dotted key, never a class.
    """
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for name in data:
        if name not in fields:
            known = ", ".join(sorted(fields))
            raise InputError(path, f"key {prefix + name!r}", f"unknown key (known: {known})")
    for name, f in fields.items():
        if name not in data and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise InputError(path, f"key {prefix + name!r}", "missing: this key is required")
    kwargs = {name: _convert(value, hints[name], path, prefix + name) for name, value in data.items()}
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise InputError(path, _where(prefix, fields, str(exc)), str(exc)) from None


_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):  # a basic string: backslash, quote and control characters escaped
        return '"' + "".join(_TOML_ESCAPES.get(c, f"\\u{ord(c):04x}" if ord(c) < 32 or ord(c) == 127 else c)
                             for c in value) + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def to_toml(obj: Any, table: str = "") -> str:
    """Write a dataclass (with nested dataclass tables) as TOML that :func:`build` reads back."""
    plain, nested = [], []
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.metadata.get("omit_default") and value == f.default:
            continue  # a key added later, left out at its default so older files keep their bytes
        if dataclasses.is_dataclass(value):
            nested.append((f.name, value))
        elif value is not None:
            plain.append(f"{f.name} = {_toml_value(value)}")
    out = ([f"[{table}]"] if table and plain else []) + plain
    for name, value in nested:
        out.append("")
        out.append(to_toml(value, f"{table}.{name}" if table else name).rstrip("\n"))
    return "\n".join(out) + "\n"
