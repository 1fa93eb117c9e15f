"""The params boundary: typed settings -> plain data -> the same typed settings."""

from __future__ import annotations

import json
from dataclasses import dataclass

from conftest import ROOT
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config
from tvcaero.settings.params import digest, from_plain, to_plain


@dataclass(frozen=True)
class _Inner:
    point: tuple[float, float, float]
    names: list[str]


@dataclass(frozen=True)
class _Outer:
    inner: _Inner
    optional: _Inner | None
    by_name: dict[str, _Inner]
    scale: float


def test_nested_dataclasses_round_trip_through_json():
    """Plain data survives JSON (what Snakemake stores and compares) and comes back as the
    same typed value: tuples as tuples, an int where a float is declared as a float."""
    value = _Outer(
        inner=_Inner((1.0, 0.0, -2.5), ["a"]),
        optional=None,
        by_name={"x": _Inner((0.0, 1.0, 0.0), [])},
        scale=2.0,
    )
    plain = json.loads(json.dumps(to_plain(value)))
    assert plain["inner"] == {"point": [1.0, 0.0, -2.5], "names": ["a"]}
    assert from_plain(_Outer, plain) == value
    assert from_plain(_Outer, {**plain, "scale": 2}).scale.__class__ is float


def test_shipped_settings_round_trip():
    """The settings of the shipped config.yaml: to_plain then from_plain gives them back."""
    config, locator = read_config(ROOT / "config.yaml", [], {})
    settings = load_settings(config, locator)
    plain = json.loads(json.dumps(to_plain(settings)))
    assert from_plain(type(settings), plain) == settings


def test_digest_changes_exactly_when_the_data_does():
    """The digest that stands for the case entries in the reduce rule's params is SHA-256 of
    the sorted-key compact JSON (computed here by hand), so it does not depend on the dicts'
    order but does change with one case's pressure."""
    import hashlib

    entries = {
        "b": {"state": {"pressure": 101325.0, "mach": 0.4}, "exports": ["b.frp"]},
        "a": {"state": {"pressure": 101325.0, "mach": 0.2}, "exports": ["a.frp"]},
    }
    text = (
        '{"a":{"exports":["a.frp"],"state":{"mach":0.2,"pressure":101325.0}},'
        '"b":{"exports":["b.frp"],"state":{"mach":0.4,"pressure":101325.0}}}'
    )
    assert digest(entries) == hashlib.sha256(text.encode()).hexdigest()
    assert digest(dict(reversed(entries.items()))) == digest(entries)
    changed = json.loads(json.dumps(entries))
    changed["b"]["state"]["pressure"] = 101000.0
    assert digest(changed) != digest(entries)
    assert digest(_Inner((1.0, 2.0, 3.0), ["x"])) == digest(
        {"point": [1.0, 2.0, 3.0], "names": ["x"]}
    )
