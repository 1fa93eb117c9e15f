"""config.yaml: schema validation, unit conversion with pint, frame checks."""

from __future__ import annotations

import copy

import pytest
import yaml

from conftest import ROOT
from tvcaero.config import load_settings
from tvcaero.errors import ConfigError

SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())


def _config(**changes):
    config = copy.deepcopy(SHIPPED)
    for dotted, value in changes.items():
        *parents, key = dotted.split(".")
        node = config
        for parent in parents:
            node = node[parent]
        if value is None:
            del node[key]
        else:
            node[key] = value
    return config


def test_shipped_config_in_si():
    """The shipped values converted by hand: 0.5 ft² = 0.5·0.3048² m², 0.5 ft, 5 ft."""
    settings = load_settings(copy.deepcopy(SHIPPED))
    assert settings.reference.area == pytest.approx(0.5 * 0.3048**2, rel=1e-12)
    assert settings.reference.length == pytest.approx(0.1524, rel=1e-12)
    assert settings.reference.moment_center == pytest.approx((1.524, 0.0, 0.0), rel=1e-12)
    assert settings.freestream.pressure == 101325.0
    assert settings.freestream.temperature == 288.15
    assert settings.freestream.gas_constant == 287.05
    assert settings.half_domain is True
    assert list(settings.frame.pitch_axis) == [0.0, -1.0, 0.0]  # x × z = −y


def test_other_units_are_converted():
    settings = load_settings(
        _config(
            **{
                "reference.area": "72 in^2",
                "freestream.temperature": "15 degC",
                "freestream.pressure": "1 atm",
            }
        )
    )
    assert settings.reference.area == pytest.approx(72 * 0.0254**2, rel=1e-12)
    assert settings.freestream.temperature == pytest.approx(288.15)
    assert settings.freestream.pressure == pytest.approx(101325.0)


def test_freestream_defaults_are_sea_level():
    """Without a freestream section the schema's defaults (the paper's sea level) apply."""
    settings = load_settings(_config(freestream=None))
    assert (settings.freestream.pressure, settings.freestream.temperature) == (101325.0, 288.15)
    assert settings.freestream.gamma == 1.4


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"reference.areaa": "1 m^2"}, "'areaa' was unexpected"),
        ({"exports.half_domain": "yes"}, "exports.half_domain: 'yes' is not of type 'boolean'"),
        ({"reference.area": "0.5 ft"}, "reference.area: '0.5 ft' is not an area"),
        ({"reference.length": "6 parsecs per fortnight"}, "reference.length"),
        ({"reference.length": "-6 in"}, "must be positive"),
        ({"freestream.pressure": "101325"}, "freestream.pressure"),
        ({"freestream.pressure": 101325}, "is not of type 'string'"),
        ({"reference.moment_center": ["5 ft", "0 ft"]}, "moment_center"),
        ({"reference.moment_center": ["5 ft", "0 ft", "0 s"]}, "moment_center[2]"),
        ({"exports.frame.lift_at_zero_alpha": [0, 0, 2]}, "not a unit vector"),
        ({"exports.frame.lift_at_zero_alpha": [1, 0, 0]}, "must be orthogonal"),
        ({"reference": None}, "'reference' is a required property"),
    ],
)
def test_bad_config_is_a_clear_error(changes, message):
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**changes))
    assert message in str(error.value)


def test_every_problem_is_listed_at_once():
    with pytest.raises(ConfigError) as error:
        load_settings(_config(**{"freestream.gama": 1.4, "reference.lenght": "1 m"}))
    assert "'gama' was unexpected" in str(error.value)
    assert "'lenght' was unexpected" in str(error.value)
