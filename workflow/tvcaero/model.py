"""The combined aerodynamic model a simulation calls every time step (paper Eqs 1a–1d).

:class:`AeroModel` reads ``fits/coefficients.json`` and evaluates the fitted static models
(Eqs 3, 4, 6) with the damping terms from the fin geometry (corrected Eqs 7–14), as
coefficients or as dimensional loads in the standard atmosphere. Inputs may be Python numbers
(a fast path with the ``math`` module, for integrators) or NumPy arrays of any broadcastable
shape (for Monte Carlo studies); scalars in give floats out.

Signs (also in the JSON's ``conventions``): α tilts the flow toward the lift direction; lift
is normal to the flow, drag along it (wind axes); the pitching moment is positive when it
restores toward α = 0, so (C_M)_q > 0 for a nose-up pitch rate; the roll-damping moment
opposes the roll rate. Rates are in rad/s, velocities in m/s, lengths in m.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import damping
from .atmosphere import standard_atmosphere
from .errors import CoefficientsFileError, TvcaeroError
from .export import SCHEMA_VERSION, fin_geometry, load_json, validate_coefficients
from .models import MODELS

_RANGE_TOLERANCE = 1e-9


class EvaluationError(TvcaeroError):
    """A model input outside what the model can represent (Mach ≥ 1, a rate without a speed)."""


class ExtrapolationWarning(UserWarning):
    """A call left the fitted range of α or Mach: the result is an extrapolation."""


class AeroModel:
    """The aerodynamic model of one coefficients file. Immutable; build it with
    :meth:`from_json` or from a loaded document."""

    __slots__ = (
        "_cg",
        "_consts",
        "_damping",
        "_document",
        "_params",
        "_source",
        "_validity",
        "_warned",
    )

    def __init__(self, document: Mapping[str, Any], source: str = "<document>"):
        _check_version(document, source)
        validate_coefficients(document, source)
        set_ = object.__setattr__
        set_(self, "_document", document)
        set_(self, "_source", source)
        set_(
            self,
            "_params",
            {
                name: {
                    p: v["value"] for p, v in document["coefficients"][name]["parameters"].items()
                }
                for name in MODELS
            },
        )
        validity = document["validity"]
        set_(
            self,
            "_validity",
            (validity["alpha_deg"]["max"], validity["mach"]["min"], validity["mach"]["max"]),
        )
        dynamic = document["dynamic"]
        geometry = {
            k: v if k == "fin_count" else v["value"] for k, v in dynamic["geometry"].items()
        }
        area = document["reference"]["area"]["value"]
        length = document["reference"]["length"]["value"]
        options = dynamic["options"]
        set_(
            self,
            "_damping",
            damping.FinSetDamping.build(
                fin_geometry(geometry),
                area,
                length,
                fin_count_factor=options["fin_count_factor"],
                body_interference=options["body_interference"],
            ),
        )
        set_(self, "_cg", geometry["cg_from_nose"])
        set_(self, "_consts", (area, length))
        set_(self, "_warned", set())

    @classmethod
    def from_json(cls, path: str | Path) -> AeroModel:
        """Load and validate a coefficients file; a clear error for a wrong schema version or
        a missing key."""
        return cls(load_json(path), str(path))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"AeroModel is immutable; cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"AeroModel is immutable; cannot delete {name!r}")

    def __repr__(self) -> str:
        return f"AeroModel({self._source!r}, schema_version={self._document['schema_version']!r})"

    @property
    def reference_area(self) -> float:
        """S_ref [m²]."""
        return self._consts[0]

    @property
    def reference_length(self) -> float:
        """d [m]."""
        return self._consts[1]

    @property
    def cg_from_nose(self) -> float:
        """x_CG the static moment was fitted about, from the nose tip [m]."""
        return self._cg

    @property
    def document(self) -> Mapping[str, Any]:
        """The coefficients document as loaded (do not modify it)."""
        return self._document

    def coefficients(
        self, alpha_deg, mach, pitch_rate=0.0, roll_rate=0.0, velocity=None, x_cg=None
    ) -> dict[str, Any]:
        """Static terms ``CL``, ``CD``, ``CM``, rate terms ``CL_q``, ``CM_q``, ``Cl_p`` and the
        totals ``CL_total``, ``CD_total``, ``CM_total``, ``Cl_total`` (Eqs 1a–1d).

        α [deg], Mach, pitch and roll rates [rad/s]; `velocity` [m/s] is needed when a rate is
        non-zero. `x_cg` [m from the nose tip] moves the moment centre from the fitted CG:
        C_M' = C_M + (x_ref − x_cg)/d·(C_L cos α + C_D sin α), and x_AC follows the CG.
        """
        scalar = _all_numbers(alpha_deg, mach, pitch_rate, roll_rate, velocity, x_cg)
        if scalar:
            return self._evaluate(
                float(alpha_deg),
                float(mach),
                float(pitch_rate),
                float(roll_rate),
                None if velocity is None else float(velocity),
                self._cg if x_cg is None else float(x_cg),
                math,
            )
        alpha, mach, q, p = (np.asarray(x, float) for x in (alpha_deg, mach, pitch_rate, roll_rate))
        v = None if velocity is None else np.asarray(velocity, float)
        cg = self._cg if x_cg is None else np.asarray(x_cg, float)
        return _broadcast(self._evaluate(alpha, mach, q, p, v, cg, np))

    def rate_derivatives(self, mach, x_cg=None) -> dict[str, Any]:
        """``CL_qhat``, ``CM_qhat``, ``Cl_phat``: the damping derivatives at zero rate per
        non-dimensional rate q̂ = q·d/(2V), p̂ = p·d/(2V) [1/rad], for consumers that want
        linear rate terms (DATCOM, JSBSim, RocketPy's LinearGenericSurface). CM_qhat is positive
        (restoring, the project's sign); a standard-convention C_mq is −CM_qhat."""
        scalar = _all_numbers(mach, x_cg)
        mach = float(mach) if scalar else np.asarray(mach, float)
        cg = self._cg if x_cg is None else (float(x_cg) if scalar else np.asarray(x_cg, float))
        self._check(0.0, mach, 0.0, 0.0, None, math if scalar else np)
        lift, moment, roll = self._damping.derivatives(mach, cg)
        result = {"CL_qhat": lift, "CM_qhat": moment, "Cl_phat": roll}
        return result if scalar else _broadcast(result)

    def loads(
        self, alpha_deg, velocity, altitude, pitch_rate=0.0, roll_rate=0.0, x_cg=None
    ) -> dict[str, Any]:
        """``lift``, ``drag`` [N], ``pitching_moment``, ``rolling_moment`` [N·m], with ``mach``,
        ``dynamic_pressure`` [Pa] and ``density`` [kg/m³], at airspeed `velocity` [m/s] and
        geometric `altitude` [m] in the ICAO standard atmosphere."""
        scalar = _all_numbers(alpha_deg, velocity, altitude, pitch_rate, roll_rate, x_cg)
        xp = math if scalar else np
        convert = float if scalar else _array
        velocity = convert(velocity)
        _check_positive(velocity, "velocity")
        air = standard_atmosphere(convert(altitude))
        mach = velocity / air.speed_of_sound
        c = self._evaluate(
            convert(alpha_deg),
            mach,
            convert(pitch_rate),
            convert(roll_rate),
            velocity,
            self._cg if x_cg is None else convert(x_cg),
            xp,
        )
        q = 0.5 * air.density * velocity * velocity
        force = q * self._consts[0]
        moment = force * self._consts[1]
        result = {
            "lift": force * c["CL_total"],
            "drag": force * c["CD_total"],
            "pitching_moment": moment * c["CM_total"],
            "rolling_moment": moment * c["Cl_total"],
            "mach": mach,
            "dynamic_pressure": q,
            "density": air.density,
        }
        return result if scalar else _broadcast(result)

    def _evaluate(self, alpha, mach, q, p, velocity, x_cg, xp) -> dict[str, Any]:
        """Eqs 1a–1d with `xp` = math (floats) or numpy (arrays); the formulas are shared."""
        self._check(alpha, mach, q, p, velocity, xp)
        params = self._params
        cl = MODELS["CL"].function(alpha, mach, **params["CL"])
        cd = MODELS["CD"].function(alpha, **params["CD"])
        cm = MODELS["CM"].function(alpha, mach, **params["CM"])
        if x_cg is not self._cg:  # C_M' = C_M + (x_ref − x_cg)/d·C_N, C_N = C_L cos α + C_D sin α
            radians = alpha * (math.pi / 180.0)
            normal = cl * xp.cos(radians) + cd * xp.sin(radians)
            cm = cm + (self._cg - x_cg) / self._consts[1] * normal
        if velocity is None:
            cl_q = cm_q = cl_p = 0.0 * alpha
        else:
            atan = math.atan if xp is math else np.arctan
            cl_q, cm_q = self._damping.pitch(q, velocity, mach, x_cg, atan)
            cl_p = self._damping.roll(p, velocity, mach)
        return {
            "CL": cl,
            "CD": cd,
            "CM": cm,
            "CL_q": cl_q,
            "CM_q": cm_q,
            "Cl_p": cl_p,
            "CL_total": cl + cl_q,
            "CD_total": cd,
            "CM_total": cm + cm_q,
            "Cl_total": cl_p,
        }

    def _check(self, alpha, mach, q, p, velocity, xp) -> None:
        if xp is math:
            high_mach = mach >= 1 or mach < 0 or not math.isfinite(mach)
            rates = q != 0 or p != 0
        else:
            high_mach = bool(np.any(~(np.isfinite(mach) & (mach >= 0) & (mach < 1))))
            rates = bool(np.any(q != 0) or np.any(p != 0))
        if high_mach:
            worst = mach if xp is math else mach[~((mach >= 0) & (mach < 1))].flat[0]
            raise EvaluationError(
                f"Mach {float(worst)!r} is outside [0, 1): the model is subsonic (Prandtl-Glauert)"
            )
        if rates and velocity is None:
            raise EvaluationError(
                "a non-zero pitch or roll rate needs the airspeed: pass velocity="
            )
        if velocity is not None:
            _check_positive(velocity, "velocity")  # (loads has checked it; coefficients has not)
        alpha_max, mach_min, mach_max = self._validity
        alpha_beyond = _beyond(abs(alpha), 0.0, alpha_max, xp)
        mach_beyond = _beyond(mach, mach_min, mach_max, xp)
        if alpha_beyond or mach_beyond:
            self._warn(alpha_beyond, mach_beyond)

    def _warn(self, alpha_beyond: bool, mach_beyond: bool) -> None:
        """One ExtrapolationWarning per model and quantity."""
        alpha_max, mach_min, mach_max = self._validity
        for name, beyond, limits in (
            ("alpha", alpha_beyond, f"|alpha| <= {alpha_max:g} deg"),
            ("Mach", mach_beyond, f"{mach_min:g} <= Mach <= {mach_max:g}"),
        ):
            if beyond and name not in self._warned:
                self._warned.add(name)
                warnings.warn(
                    f"{self._source}: {name} outside the fitted range ({limits}); the models "
                    "are extrapolated (warned once per model)",
                    ExtrapolationWarning,
                    stacklevel=5,
                )


def _array(value) -> np.ndarray:
    return np.asarray(value, float)


#: Python and NumPy scalar types: these take the fast scalar path and give floats back.
_NUMBER_TYPES = frozenset(
    (float, int, type(None), np.float64, np.float32, np.float16, np.int64, np.int32)
)


def _all_numbers(*values) -> bool:
    """True if every value is a Python number (or None): the fast scalar path applies."""
    return _NUMBER_TYPES.issuperset(map(type, values))


def _beyond(value, low: float, high: float, xp) -> bool:
    if xp is math:
        return value < low - _RANGE_TOLERANCE or value > high + _RANGE_TOLERANCE
    return bool(np.any((value < low - _RANGE_TOLERANCE) | (value > high + _RANGE_TOLERANCE)))


def _check_positive(value, name: str) -> None:
    positive = value > 0 if type(value) is float else bool(np.all(np.asarray(value) > 0))
    if not positive:
        raise EvaluationError(f"{name} must be positive (m/s); got {value!r}")


def _broadcast(result: dict[str, Any]) -> dict[str, Any]:
    """The array results, all of the inputs' common shape."""
    shape = np.broadcast_shapes(*(np.shape(v) for v in result.values()))
    return {
        k: np.broadcast_to(np.asarray(v, float), shape).copy()
        if np.shape(v) != shape
        else np.asarray(v, float)
        for k, v in result.items()
    }


def _check_version(document: Any, source: str) -> None:
    if not isinstance(document, Mapping):
        raise CoefficientsFileError(
            f"{source}: expected a JSON object, got {type(document).__name__}"
        )
    found = document.get("schema_version")
    if found != SCHEMA_VERSION:
        raise CoefficientsFileError(
            f"{source}: schema_version {found!r}, but this tvcaero reads {SCHEMA_VERSION!r}; "
            "write the file again with this version (run `snakemake` in the project)"
        )
