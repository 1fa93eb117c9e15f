"""The ICAO standard atmosphere at a geometric altitude: density, speed of sound, pressure.

The layer table and the constants are ambiance's (``ambiance.CONST``, ICAO Doc 7488, 1993), and
the tests check every value against ``ambiance.Atmosphere`` over its whole range. The formulas
are evaluated here rather than by calling ``ambiance.Atmosphere`` because the evaluator runs
inside trajectory integrators: ambiance recomputes its layer parameters on every call (about
300 µs for one altitude, 0.7 s for 10⁶), which alone would break the evaluator's speed targets.
"""

from __future__ import annotations

import bisect
import math
from typing import Any, NamedTuple

import numpy as np
from ambiance import CONST

from tvcaero.errors import TvcaeroError

_BASES = np.array([row[0] for row in CONST.LAYER_SPEC_PROP], dtype=float)  # H_b [m]
_TEMPERATURES = np.array([row[1] for row in CONST.LAYER_SPEC_PROP], dtype=float)  # T_b [K]
_LAPSE = np.array([row[2] for row in CONST.LAYER_SPEC_PROP], dtype=float)  # β [K/m]
_PRESSURES = np.array([row[3] for row in CONST.LAYER_SPEC_PROP], dtype=float)  # p_b [Pa]
_BASE_LIST = _BASES.tolist()
_ROWS = [tuple(map(float, row[:4])) for row in CONST.LAYER_SPEC_PROP]
_LAST_LAYER = len(_ROWS) - 2  # the table's last row only marks the top (80 km geopotential)
ALTITUDE_RANGE = (float(CONST.h_min), float(CONST.h_max))  # geometric [m]


class AtmosphereRangeError(TvcaeroError):
    """An altitude outside the standard atmosphere's table (−5 km to 81 km geometric)."""


class AirState(NamedTuple):
    """Density [kg/m³], speed of sound [m/s], pressure [Pa] and temperature [K]."""

    density: Any
    speed_of_sound: Any
    pressure: Any
    temperature: Any


def standard_atmosphere(altitude) -> AirState:
    """The ICAO standard atmosphere at geometric `altitude` [m] (a number or an array).

    H = r·h/(r + h) is the geopotential height; in the layer with base H_b, T_b, p_b and lapse
    rate β: T = T_b + β(H − H_b), p = p_b·(T/T_b)^(−g₀/(βR)) (p_b·exp(−g₀(H − H_b)/(RT)) where
    β = 0), ρ = p/(RT), a = √(κRT). Raises :class:`AtmosphereRangeError` outside the table.
    """
    if type(altitude) is float or np.ndim(altitude) == 0:
        return _scalar(float(altitude))
    h = np.asarray(altitude, dtype=float)
    _check_range(float(h.min(initial=np.inf)), float(h.max(initial=-np.inf)), h.size)
    geopotential = CONST.r * h / (CONST.r + h)
    if h.size == 0:
        return AirState(h.copy(), h.copy(), h.copy(), h.copy())
    low, high = _layer(float(geopotential.min())), _layer(float(geopotential.max()))
    if low == high:  # one layer (the usual case): its constants are plain numbers
        return _state(geopotential, *_ROWS[low], np.exp, np.sqrt)
    layer = np.clip(np.searchsorted(_BASES, geopotential, side="right") - 1, 0, _LAST_LAYER)
    base, lapse = _BASES[layer], _LAPSE[layer]
    temperature = _TEMPERATURES[layer] + lapse * (geopotential - base)
    with np.errstate(divide="ignore", invalid="ignore"):
        exponent = np.where(lapse != 0, -CONST.g_0 / (lapse * CONST.R), 0.0)
        graded = _PRESSURES[layer] * (temperature / _TEMPERATURES[layer]) ** exponent
    isothermal = _PRESSURES[layer] * np.exp(
        -CONST.g_0 * (geopotential - base) / (CONST.R * temperature)
    )
    pressure = np.where(lapse != 0, graded, isothermal)
    return AirState(
        pressure / (CONST.R * temperature),
        np.sqrt(CONST.kappa * CONST.R * temperature),
        pressure,
        temperature,
    )


def _layer(geopotential: float) -> int:
    return min(max(bisect.bisect_right(_BASE_LIST, geopotential) - 1, 0), _LAST_LAYER)


def _state(geopotential, base, base_temperature, lapse, base_pressure, exp, sqrt) -> AirState:
    """The layer formulas for one layer's constants (`exp`, `sqrt`: math or numpy)."""
    temperature = base_temperature + lapse * (geopotential - base)
    if lapse != 0:
        pressure = base_pressure * (temperature / base_temperature) ** (
            -CONST.g_0 / (lapse * CONST.R)
        )
    else:
        pressure = base_pressure * exp(-CONST.g_0 * (geopotential - base) / (CONST.R * temperature))
    return AirState(
        pressure / (CONST.R * temperature),
        sqrt(CONST.kappa * CONST.R * temperature),
        pressure,
        temperature,
    )


def _scalar(h: float) -> AirState:
    """The same formulas with the math module, for one altitude (about 1 µs)."""
    if not ALTITUDE_RANGE[0] - 1e-6 <= h <= ALTITUDE_RANGE[1] + 1e-6:
        _check_range(h, h, 1)
    geopotential = CONST.r * h / (CONST.r + h)
    return _state(geopotential, *_ROWS[_layer(geopotential)], math.exp, math.sqrt)


def _check_range(low: float, high: float, size: int) -> None:
    if size == 0:
        return
    if not (ALTITUDE_RANGE[0] - 1e-6 <= low and high <= ALTITUDE_RANGE[1] + 1e-6):
        bad = low if low < ALTITUDE_RANGE[0] else high
        raise AtmosphereRangeError(
            f"altitude {bad!r} m is outside the standard atmosphere's range "
            f"{ALTITUDE_RANGE[0]:g} m to {ALTITUDE_RANGE[1]:g} m (geometric)"
        )
