"""The one conversion between the library's typed settings and the plain values that cross the
Snakemake ``params:`` boundary.

Snakemake compares a rule's params between runs (a changed value reruns the rule) and hands
them to the job's script, so they must be plain data: dicts, lists, strings, numbers, booleans
and None. The library takes and returns frozen dataclasses (:mod:`tvcaero.settings.config`). A rule
passes ``to_plain(value)``; its script calls ``from_plain(Type, sm.params.x)``. Nothing else
converts between the two. Data too large to record as a param (every case's manifest entry)
crosses as its :func:`digest` instead.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import types
import typing
from functools import cache
from typing import Any, TypeVar

T = TypeVar("T")


def to_plain(value: Any) -> Any:
    """`value` as plain data: a dataclass becomes a dict of its fields (in field order), a tuple
    a list; dicts, lists and scalars are converted item by item."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {key: to_plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(item) for item in value]
    return value


def digest(value: Any) -> str:
    """SHA-256 (hex) of the canonical JSON (sorted keys, no spaces) of ``to_plain(value)``: the
    param of data too large for Snakemake to record (it stores each param as text in
    ``.snakemake/metadata``, once per output), which changes exactly when the data does, so that
    Snakemake's params trigger still reruns the rule; the ``run:`` block reads the data itself
    from the Snakefile's globals."""
    text = json.dumps(to_plain(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def from_plain(kind: type[T] | Any, data: Any) -> T:
    """Rebuild a value of type `kind` (a dataclass, or a type built from dataclasses, tuples,
    lists, dicts, ``X | None`` and scalars) from what :func:`to_plain` made of it."""
    origin, arguments = typing.get_origin(kind), typing.get_args(kind)
    if dataclasses.is_dataclass(kind):
        hints = _field_types(kind)
        return kind(**{name: from_plain(hints[name], item) for name, item in data.items()})
    if origin in (typing.Union, types.UnionType):
        if data is None:
            return None  # type: ignore[return-value]
        (inner,) = (a for a in arguments if a is not type(None))
        return from_plain(inner, data)
    if origin is tuple:
        if len(arguments) == 2 and arguments[1] is Ellipsis:
            return tuple(from_plain(arguments[0], item) for item in data)  # type: ignore[return-value]
        return tuple(from_plain(a, item) for a, item in zip(arguments, data, strict=True))  # type: ignore[return-value]
    if origin is list:
        return [from_plain(arguments[0], item) for item in data]  # type: ignore[return-value]
    if origin is dict:
        return {key: from_plain(arguments[1], item) for key, item in data.items()}  # type: ignore[return-value]
    if kind is float:
        return float(data)  # type: ignore[return-value]
    return data


@cache
def _field_types(kind: type) -> dict[str, Any]:
    """The resolved type of each field of dataclass `kind` (its annotations are strings)."""
    return typing.get_type_hints(kind)
