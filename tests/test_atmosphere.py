"""The ICAO standard atmosphere of tvcaero.aero.atmosphere, checked against the ISA tables and
against ambiance.Atmosphere (the reference implementation) over its whole range."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ambiance import Atmosphere
from hypothesis import given, settings
from hypothesis import strategies as st

from tvcaero.aero.atmosphere import AtmosphereRangeError, standard_atmosphere
from tvcaero.errors import TvcaeroError

R_EARTH = 6_356_766.0  # m, ICAO Doc 7488 (ambiance.CONST.r); typed here, not read from ambiance
H_MIN, H_MAX = -5004.0, 81020.0  # geometric limits of the table [m]
#: Layer bases in geopotential metres (ICAO): troposphere, tropopause, stratosphere (2),
#: stratopause, mesosphere (2), top.
GEOPOTENTIAL_BOUNDARIES = (
    -5000.0,
    0.0,
    11000.0,
    20000.0,
    32000.0,
    47000.0,
    51000.0,
    71000.0,
    80000.0,
)
FIELDS = ("density", "speed_of_sound", "pressure", "temperature")


def geometric(geopotential: float) -> float:
    """h = r·H/(r − H), geometric altitude of a geopotential height."""
    return R_EARTH * geopotential / (R_EARTH - geopotential)


def boundary_altitudes() -> list[float]:
    """Every layer boundary as a geometric altitude, with its floating-point neighbours."""
    values = [H_MIN, H_MAX]
    for base in GEOPOTENTIAL_BOUNDARIES:
        h = geometric(base)
        values += [h, math.nextafter(h, -math.inf), math.nextafter(h, math.inf)]
    return sorted(h for h in values if H_MIN <= h <= H_MAX)


def assert_matches_ambiance(state, altitudes, rel=1e-12):
    reference = Atmosphere(np.asarray(altitudes, float).ravel())
    for name in FIELDS:
        ours = np.asarray(getattr(state, name), float).ravel()
        np.testing.assert_allclose(ours, getattr(reference, name), rtol=rel, atol=0, err_msg=name)


def test_issue_requirement_at_3000_m():
    """ISA at 3000 m: ρ = 0.9093 kg/m³, a = 328.6 m/s (the issue's numbers)."""
    air = standard_atmosphere(3000.0)
    assert air.density == pytest.approx(0.9093, abs=5e-5)
    assert air.speed_of_sound == pytest.approx(328.6, abs=0.05)


def test_sea_level():
    """ISA sea level: ρ = 1.225 kg/m³, a = 340.29 m/s, p = 101325 Pa, T = 288.15 K."""
    air = standard_atmosphere(0.0)
    assert air.density == pytest.approx(1.225, abs=5e-4)
    assert air.speed_of_sound == pytest.approx(340.29, abs=5e-3)
    assert air.pressure == pytest.approx(101325.0, rel=1e-12)
    assert air.temperature == pytest.approx(288.15, rel=1e-12)


def test_tropopause_by_hand():
    """At H = 11 km: T = 288.15 − 0.0065·11000 = 216.65 K, a = √(1.4·287.05287·216.65)."""
    air = standard_atmosphere(geometric(11000.0))
    assert air.temperature == pytest.approx(216.65, rel=1e-12)
    assert air.speed_of_sound == pytest.approx(math.sqrt(1.4 * 287.05287 * 216.65), rel=1e-9)


@pytest.mark.parametrize("altitude", boundary_altitudes())
def test_scalar_matches_ambiance_at_layer_boundaries(altitude):
    """Each boundary (and the floats either side) falls in the same layer as ambiance's."""
    air = standard_atmosphere(altitude)
    for name in FIELDS:
        assert type(getattr(air, name)) is float
    assert_matches_ambiance(air, [altitude])


def test_vector_matches_ambiance_at_layer_boundaries():
    """The same boundaries as one array (many layers in one call)."""
    altitudes = np.array(boundary_altitudes())
    assert_matches_ambiance(standard_atmosphere(altitudes), altitudes)


def test_vector_spanning_every_layer_matches_ambiance():
    """2001 altitudes from −5004 m to 81020 m in one call."""
    altitudes = np.linspace(H_MIN, H_MAX, 2001)
    state = standard_atmosphere(altitudes)
    assert state.density.shape == (2001,)
    assert_matches_ambiance(state, altitudes)


def test_vector_within_one_layer_matches_ambiance():
    """A vector inside the troposphere (the one-layer fast path)."""
    altitudes = np.linspace(100.0, 10_000.0, 50)
    assert_matches_ambiance(standard_atmosphere(altitudes), altitudes)


@settings(max_examples=150, deadline=None)
@given(st.floats(H_MIN, H_MAX))
def test_scalar_matches_ambiance_anywhere(altitude):
    """Any scalar altitude in the table's range."""
    assert_matches_ambiance(standard_atmosphere(altitude), [altitude])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(H_MIN, H_MAX), min_size=1, max_size=30))
def test_vector_matches_ambiance_anywhere(altitudes):
    """Any vector of altitudes, one layer or several."""
    assert_matches_ambiance(standard_atmosphere(np.array(altitudes)), altitudes)


@pytest.mark.parametrize(
    "altitude, shape",
    [
        (1500, None),  # int
        (1500.0, None),  # float
        (np.float64(1500.0), None),  # NumPy scalar
        (np.array(1500.0), None),  # 0-d array
        ([0.0, 1500.0, 30_000.0], (3,)),  # list
        (np.array([0.0, 1500.0, 30_000.0]), (3,)),  # 1-D
        (np.array([[0.0, 1500.0], [12_000.0, 60_000.0]]), (2, 2)),  # 2-D, several layers
        (np.array([[100.0, 200.0], [300.0, 400.0]]), (2, 2)),  # 2-D, one layer
    ],
)
def test_input_kinds(altitude, shape):
    """Scalars (int, float, NumPy) give floats; lists and arrays keep their shape; every value
    equals ambiance's."""
    air = standard_atmosphere(altitude)
    for name in FIELDS:
        value = getattr(air, name)
        if shape is None:
            assert type(value) is float, name
        else:
            assert np.shape(value) == shape, name
    assert_matches_ambiance(air, altitude)


def test_empty_array_gives_empty_results():
    """An empty altitude array gives empty arrays (the range check already allows size 0)."""
    air = standard_atmosphere(np.array([]))
    for name in FIELDS:
        assert np.shape(getattr(air, name)) == (0,)


@pytest.mark.parametrize(
    "altitude",
    [-5010.0, 81_100.0, 1e6, -1e5, [0.0, 90_000.0], np.array([[-6000.0, 0.0]]), math.nan],
)
def test_out_of_range_raises_naming_the_limits(altitude):
    """Outside −5004 m … 81020 m (geometric): AtmosphereRangeError (a TvcaeroError) with both
    limits in the message."""
    with pytest.raises(AtmosphereRangeError) as raised:
        standard_atmosphere(altitude)
    assert isinstance(raised.value, TvcaeroError)
    message = str(raised.value)
    assert "-5004" in message and "81020" in message


def test_limits_themselves_are_accepted():
    """The table's ends are inside the range (scalar and vector)."""
    standard_atmosphere(H_MIN)
    standard_atmosphere(H_MAX)
    standard_atmosphere(np.array([H_MIN, H_MAX]))
