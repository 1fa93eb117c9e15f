"""Reading config files as plain data: YAML 1.2 core schema, nothing executed, every key located.

Snakemake's own ``configfile:`` loader evaluates YTE templates (a file with ``__use_yte__:
true`` runs the Python in its ``?...`` values), reads ``1e308`` as a string (YAML 1.1) and lets
the last of two equal keys win. The workflow therefore reads ``config.yaml`` here instead:
:class:`StrictLoader` refuses duplicate keys, tags, anchors and ``__use_yte__``, and resolves
scalars by the YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution). Each
value's file and line are kept (:class:`Locator`) so that later checks can name them.
"""

from __future__ import annotations

import collections.abc
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import yaml

from tvcaero.errors import ConfigError

#: The key that turns on Snakemake's YTE templating (code execution) for a config file.
YTE_KEY = "__use_yte__"

_CORE = "tag:yaml.org,2002:"


def _refuse(mark: yaml.Mark | None, message: str) -> ConfigError:
    where = "" if mark is None else f"{mark.name}, line {mark.line + 1}: "
    return ConfigError(where + message)


class StrictLoader(yaml.SafeLoader):
    """A SafeLoader for plain data: YAML 1.2 core scalars, no tags, anchors, aliases,
    duplicate keys or ``__use_yte__``."""

    #: replaced by the YAML 1.2 core schema's below
    yaml_implicit_resolvers: ClassVar[dict[str, list]] = {}

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or event.anchor is not None:
            raise _refuse(
                event.start_mark,
                "anchors and aliases (&name, *name) are not read: write the value out",
            )
        if event.tag is not None:
            tag = event.tag.replace(_CORE, "!!")
            raise _refuse(
                event.start_mark,
                f"the tag {tag} is not read: a config file holds plain data (strings, numbers, "
                "true/false, lists, mappings) and nothing in it is executed; remove the tag",
            )
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, collections.abc.Hashable):
                raise _refuse(key_node.start_mark, f"the key {key!r} is not a name")
            if key == YTE_KEY:
                raise _refuse(
                    key_node.start_mark,
                    f"{YTE_KEY} asks Snakemake to evaluate this file as a YTE template, that is "
                    "to run code from it; tvcaero reads config files as data only: remove the key",
                )
            if key in seen:
                raise _refuse(
                    key_node.start_mark,
                    f"the key {key!r} appears twice (first on line {seen[key] + 1}); keep one",
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


def _core_int(loader: StrictLoader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node)
    base = {"0o": 8, "0x": 16}.get(text[:2], 10)
    try:
        return int(text[2:] if base != 10 else text, base)
    except ValueError as e:  # more digits than Python converts (4300)
        raise _refuse(node.start_mark, f"{e}") from e


def _core_float(loader: StrictLoader, node: yaml.ScalarNode) -> float:
    text = loader.construct_scalar(node)
    special = text.lstrip("+-").lower()
    if special in (".inf", ".nan"):
        return float(text.replace(".", "", 1))
    return float(text)


def _core_bool(loader: StrictLoader, node: yaml.ScalarNode) -> bool:
    return loader.construct_scalar(node).lower() == "true"


# YAML 1.2.2, 10.3.2 (core schema): the implicit tags of plain scalars, in resolution order.
for _tag, _pattern, _first in (
    ("null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
    ("bool", r"^(?:true|True|TRUE|false|False|FALSE)$", list("tTfF")),
    ("int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", list("-+0123456789")),
    (
        "float",
        r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        list("-+.0123456789"),
    ),
):
    StrictLoader.add_implicit_resolver(_CORE + _tag, re.compile(_pattern), _first)
StrictLoader.add_constructor(_CORE + "int", _core_int)
StrictLoader.add_constructor(_CORE + "float", _core_float)
StrictLoader.add_constructor(_CORE + "bool", _core_bool)


@dataclass
class Locator:
    """Where each value of a merged config came from: ``"config.yaml, line 17"`` or
    ``"--config"``, by key path (``reference.area``, ``reference.moment_center[1]``)."""

    sources: dict[str, str] = field(default_factory=dict)

    def at(self, path: str) -> str:
        """`path` prefixed with its file and line (or its nearest located parent's)."""
        key = path
        while key not in self.sources:
            parent = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", key)
            if parent == key:
                return path
            key = parent
        return f"{self.sources[key]}: {path}"


def read_config(
    path: str | Path | None,
    extra_files: Iterable[str | Path] = (),
    overrides: Mapping[str, Any] | None = None,
) -> tuple[dict[str, Any], Locator]:
    """The config of a run: `path` (``None`` for none, as Snakemake's
    ``--replace-workflow-config``), then each of `extra_files` (``--configfile``), then
    `overrides` (``--config KEY=VALUE``), merged the way Snakemake merges them
    (:func:`snakemake.utils.update_config`: nested mappings key by key)."""
    config: dict[str, Any] = {}
    locator = Locator()
    files = ([] if path is None else [path]) + [_relative(f) for f in extra_files]
    for file in files:
        data, lines = load_yaml(file)
        _merge(config, data)
        locator.sources.update(lines)
    if overrides:
        _merge(config, overrides)
        locator.sources.update({key: "--config" for key, _ in _items(overrides)})
    _refuse_non_finite(config, locator)
    return config, locator


def _relative(path: str | Path) -> Path:
    """`path` relative to the working directory if it lies in it (Snakemake makes the
    ``--configfile`` paths absolute; messages show them as typed)."""
    try:
        return Path(path).relative_to(Path.cwd())
    except ValueError:
        return Path(path)


def load_yaml(path: str | Path) -> tuple[dict[str, Any], dict[str, str]]:
    """The mapping in the YAML file at `path` and the file and line of each key path."""
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{name}: cannot read the config file ({e})") from e
    loader = StrictLoader(text)
    loader.name = name  # marks name the file as given, not "<unicode string>"
    try:
        node = loader.get_single_node()
        data = {} if node is None else loader.construct_document(node)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise _refuse(mark, f"not valid YAML: {e.problem or e.context}") from e
    finally:
        loader.dispose()
    if not isinstance(data, dict):
        raise ConfigError(f"{name}: the config must be a mapping of keys to values")
    return data, {path_: f"{name}, line {line}" for path_, line in _lines(node)}


def _lines(node: yaml.Node | None, prefix: str = "") -> Iterable[tuple[str, int]]:
    """(key path, 1-based line) of every value under `node`."""
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            path = f"{prefix}.{key_node.value}" if prefix else str(key_node.value)
            yield path, key_node.start_mark.line + 1
            yield from _lines(value_node, path)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            path = f"{prefix}[{index}]"
            yield path, item.start_mark.line + 1
            yield from _lines(item, path)


def _items(data: Any, prefix: str = "") -> Iterable[tuple[str, Any]]:
    """(key path, value) of everything in `data`, paths spelled as :func:`_lines` does."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            path = f"{prefix}.{key}" if prefix else str(key)
            yield path, value
            yield from _items(value, path)
    elif isinstance(data, list):
        for index, item in enumerate(data):
            yield f"{prefix}[{index}]", item
            yield from _items(item, f"{prefix}[{index}]")


def _merge(config: dict[str, Any], overrides: Mapping[str, Any]) -> None:
    from snakemake.utils import update_config

    update_config(config, dict(overrides))


def _refuse_non_finite(config: dict[str, Any], locator: Locator) -> None:
    """No number of the config is infinite or NaN (``1e309`` reads as infinity, and a JSON
    schema's bounds let NaN through)."""
    for path, value in _items(config):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{locator.at(path)}: {value} is not a finite number; give one")
