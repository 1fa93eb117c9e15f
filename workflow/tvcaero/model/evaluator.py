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

from tvcaero.aero import damping
from tvcaero.aero.atmosphere import standard_atmosphere
from tvcaero.aero.models import CUSTOM, MODELS, ModelSpec, spec_of
from tvcaero.errors import CoefficientsFileError, TvcaeroError
from tvcaero.fit.document import (
    READABLE_SCHEMA_VERSIONS,
    fin_set,
    load_json,
    max_mach,
    validate_coefficients,
)

_RANGE_TOLERANCE = 1e-9
#: The arguments of :meth:`AeroModel.coefficients` and :meth:`AeroModel.loads`, in order,
#: for the messages that name one.
_COEFFICIENT_INPUTS = ("alpha_deg", "mach", "pitch_rate", "roll_rate", "velocity", "x_cg")
_LOAD_INPUTS = ("alpha_deg", "velocity", "altitude", "pitch_rate", "roll_rate", "x_cg")


class EvaluationError(TvcaeroError):
    """A model input the model cannot represent: None, NaN or infinite, Mach above the file's
    max_mach, a rate without a speed."""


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
        "_functions",
        "_params",
        "_scatter",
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
        set_(self, "_functions", _functions(document, self._params))
        set_(self, "_scatter", {})
        validity = document["validity"]
        set_(
            self,
            "_validity",
            (
                validity["alpha_deg"]["max"],
                validity["mach"]["min"],
                validity["mach"]["max"],
                max_mach(document),
            ),
        )
        dynamic = document["dynamic"]
        area = document["reference"]["area"]["value"]
        length = document["reference"]["length"]["value"]
        options = dynamic["options"]
        set_(
            self,
            "_damping",
            damping.FinSetDamping.build(
                fin_set(document),
                area,
                length,
                fin_count_factor=options["fin_count_factor"],
                body_interference=options["body_interference"],
            ),
        )
        set_(self, "_cg", dynamic["geometry"]["cg_from_nose"]["value"])
        set_(self, "_consts", (area, length))
        set_(self, "_warned", set())

    @classmethod
    def from_json(cls, path: str | Path) -> AeroModel:
        """Load and validate a coefficients file; a :class:`CoefficientsFileError` naming it for
        a file that is not UTF-8 JSON, a wrong schema version, a missing key, a number that
        is not finite, or a model with a pole at or below its max_mach."""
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
    def max_mach(self) -> float:
        """The highest Mach number the model is evaluated at (config ``model.max_mach``)."""
        return self._validity[3]

    @property
    def document(self) -> Mapping[str, Any]:
        """The coefficients document as loaded (do not modify it); a model of :meth:`sample`
        shares its parent's document, whose parameters are the fit's, not the draw's."""
        return self._document

    @property
    def parameters(self) -> dict[str, dict[str, float]]:
        """The static models' parameters this model evaluates, per coefficient: the fit's, or
        for a model of :meth:`sample` its ensemble row."""
        return {name: dict(values) for name, values in self._params.items()}

    def sample(self, n: int, seed: int | None = None, kind: str = "estimation") -> list[AeroModel]:
        """`n` models for Monte Carlo runs, drawn with ``numpy.random.default_rng(seed)``.

        ``kind="estimation"`` (the default): each model has the static parameters of one row
        of the file's bootstrap ensembles (row i of every coefficient's ``ensemble``, rows drawn
        uniformly with replacement): the uncertainty of the fitted curves. ``kind="prediction"``
        adds to each coefficient of each model what a new CFD case would scatter by
        (``coefficients/<C>/prediction``, 1.4.0 files): a relative offset e = σ·T (σ the
        cases' relative scatter, T Student-t on its degrees of freedom) and, when the file has a
        model-form term, z·σ_mf(α, M) (z standard normal, σ_mf growing outside the fitted
        range), so C' = C·(1 + e + z·σ_mf(α, M)), constant over a run. The damping block and
        everything else are this model's; nothing is read or validated again (the file's
        ensemble rows were checked with it, poles included).

        A file before schema 1.3.0 has no ensemble, and one before 1.4.0 no prediction block:
        a :class:`CoefficientsFileError` says to write it again. The covariance is not used
        instead: for the Prandtl–Glauert fits the linearised errors misstate the spread."""
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
            raise EvaluationError(f"n must be a whole number >= 0; got {n!r}")
        if kind not in ("estimation", "prediction"):
            raise EvaluationError(f"kind must be 'estimation' or 'prediction'; got {kind!r}")
        coefficients = self._document["coefficients"]
        needs = {"ensemble": "1.3.0"} | ({"prediction": "1.4.0"} if kind == "prediction" else {})
        missing = [(name, key) for key in needs for name in MODELS if key not in coefficients[name]]
        if missing:
            name, key = missing[0]
            raise CoefficientsFileError(
                f"{self._source}: schema_version {self._document['schema_version']!r} has no "
                f"{key} (coefficients/{name}/{key}), which sample(kind={kind!r}) draws from: it "
                f"needs a file of schema {needs[key]} or newer; write it again (run `snakemake` "
                "in the project with this tvcaero)"
            )
        ensembles = {name: coefficients[name]["ensemble"] for name in MODELS}
        size = min(len(e["values"]) for e in ensembles.values())
        generator = np.random.default_rng(seed)
        rows = generator.integers(0, size, size=n)
        scatter = None
        if kind == "prediction":
            blocks = [coefficients[name]["prediction"] for name in MODELS]
            dof = np.array([max(block["dof"], 1) for block in blocks])
            offsets = generator.standard_t(dof, size=(n, len(MODELS))) * np.array(
                [block["relative_scatter"] for block in blocks]
            )
            forms = generator.standard_normal((n, len(MODELS)))
            scatter = (offsets, forms)
        return [
            self._drawn(
                {
                    name: dict(zip(e["parameters"], e["values"][row], strict=True))
                    for name, e in ensembles.items()
                },
                None
                if scatter is None
                else {
                    name: (float(scatter[0][i, j]), float(scatter[1][i, j]))
                    for j, name in enumerate(MODELS)
                },
            )
            for i, row in enumerate(rows.tolist())
        ]

    @property
    def scatter(self) -> dict[str, tuple[float, float]]:
        """Per coefficient, the (e, z) of a prediction draw (:meth:`sample`,
        :meth:`scattered`): the model evaluates C' = C·(1 + e + z·σ_mf(α, M)); empty for a
        model without (the fit's, or an estimation draw)."""
        return dict(self._scatter)

    def scattered(self, scatter: Mapping[str, tuple[float, float]]) -> AeroModel:
        """This model's static parameters with the prediction scatter `scatter` = {"CL": (e,
        z), "CD": …, "CM": …} in place of any it has: C' = C·(1 + e + z·σ_mf(α, M))
        (:meth:`sample`; σ_mf from the file's prediction blocks, a 1.4.0 file). How a draw
        is flown again from its recorded e and z (the Monte Carlo's ``fly_row``)."""
        if set(scatter) != set(MODELS):
            raise EvaluationError(
                f"scatter needs (e, z) for each of {', '.join(MODELS)}; got {sorted(scatter)}"
            )
        coefficients = self._document["coefficients"]
        missing = [name for name in MODELS if "prediction" not in coefficients[name]]
        if missing:
            raise CoefficientsFileError(
                f"{self._source}: schema_version {self._document['schema_version']!r} has no "
                f"prediction (coefficients/{missing[0]}/prediction), which a scattered model "
                "needs: write it again (run `snakemake` in the project with this tvcaero)"
            )
        return self._drawn(self._params, {name: scatter[name] for name in MODELS})

    def prediction_half_width(self, alpha_deg, mach) -> dict[str, np.ndarray]:
        """The 95 % prediction half-width of a new CFD case of C_L, C_D and C_M at α [deg] and
        Mach (arrays): t_95·√(s_est² + (σ·f)² + (σ_mf·f)²) (:mod:`tvcaero.fit.uncertainty`,
        :class:`~tvcaero.fit.uncertainty.Prediction`); a 1.4.0 file."""
        from tvcaero.fit.uncertainty import Prediction

        alpha, mach = np.broadcast_arrays(np.asarray(alpha_deg, float), np.asarray(mach, float))
        coefficients = self._document["coefficients"]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            values = self.coefficients(alpha, mach)
        out = {}
        for name in MODELS:
            block = coefficients[name]
            spec = spec_of(name, block)
            ensemble = block["ensemble"]
            columns = [ensemble["parameters"].index(p) for p in spec.parameters]
            sets = np.asarray(ensemble["values"], float)[:, columns]
            flat = {"alpha": alpha.ravel(), "mach": mach.ravel()}
            arguments = {k: flat[k] for k in spec.independent}
            curves = spec.function(
                **{k: v[None, :] for k, v in arguments.items()},
                **{p: sets[:, [j]] for j, p in enumerate(spec.parameters)},
            )
            spread = np.broadcast_to(curves, (len(sets), alpha.size)).std(axis=0, ddof=1)
            prediction = Prediction.from_block(block["prediction"], self._document["validity"])
            width = prediction.half_width(values[name].ravel(), spread, flat["alpha"],
                                          flat["mach"])  # fmt: skip
            out[name] = width.reshape(alpha.shape)
        return out

    def _drawn(self, params: dict[str, dict[str, float]], scatter=None) -> AeroModel:
        """A copy of this model with the static parameters `params` (its model functions bound
        to them) and, for a prediction draw, `scatter` = {coefficient: (offset e, model-form
        draw z)}; nothing re-validated."""
        drawn = object.__new__(AeroModel)
        for slot in AeroModel.__slots__:
            object.__setattr__(drawn, slot, getattr(self, slot))
        object.__setattr__(drawn, "_params", params)
        functions = _functions(self._document, params)
        if scatter is not None:
            from tvcaero.fit.uncertainty import Prediction

            validity = self._document["validity"]
            coefficients = self._document["coefficients"]
            functions = tuple(
                tuple(
                    _scattered(
                        f, Prediction.from_block(coefficients[name]["prediction"], validity),
                        *scatter[name],
                    )
                    for name, f in zip(MODELS, group, strict=True)
                )
                for group in functions
            )  # fmt: skip
        object.__setattr__(drawn, "_functions", functions)
        object.__setattr__(drawn, "_scatter", dict(scatter or {}))
        object.__setattr__(drawn, "_warned", set())
        return drawn

    def coefficients(
        self, alpha_deg, mach, pitch_rate=0.0, roll_rate=0.0, velocity=None, x_cg=None
    ) -> dict[str, Any]:
        """Static terms ``CL``, ``CD``, ``CM``, rate terms ``CL_q``, ``CM_q``, ``Cl_p`` and the
        totals ``CL_total``, ``CD_total``, ``CM_total``, ``Cl_total`` (Eqs 1a–1d).

        α [deg], Mach, pitch and roll rates [rad/s]; `velocity` [m/s] is needed when a rate is
        non-zero. `x_cg` [m from the nose tip] moves the moment centre from the fitted CG:
        C_M' = C_M + (x_ref − x_cg)/d·(C_L cos α + C_D sin α), and x_AC follows the CG.
        Every input must be finite (None only for `velocity` and `x_cg`): an
        :class:`EvaluationError` names the one that is not.
        """
        values = (alpha_deg, mach, pitch_rate, roll_rate, velocity, x_cg)
        if _all_numbers(*values):
            try:
                a, m, q, p = float(alpha_deg), float(mach), float(pitch_rate), float(roll_rate)
            except TypeError:
                _refuse_none(_COEFFICIENT_INPUTS[:4], values)
            v = None if velocity is None else float(velocity)
            cg = self._cg if x_cg is None else float(x_cg)
            if (a + m + q + p + cg + (v or 0.0)) * 0.0 != 0.0:  # a NaN or ±inf (or an overflow)
                _check_finite(_COEFFICIENT_INPUTS, (a, m, q, p, v, cg))
            return self._evaluate(a, m, q, p, v, cg, math)
        a, m, q, p = map(_array, _COEFFICIENT_INPUTS[:4], values[:4])
        v = None if velocity is None else _array("velocity", velocity)
        cg = self._cg if x_cg is None else _array("x_cg", x_cg)
        return _broadcast(self._evaluate(a, m, q, p, v, cg, np))

    def extrapolated(self, alpha_deg, mach) -> np.ndarray:
        """True where (α [deg], Mach) leaves the fitted range (|α| above its largest α, Mach
        outside its range, each to 1e-9): where the models are extrapolations, and a call
        warns (:class:`ExtrapolationWarning`)."""
        alpha_max, mach_min, mach_max, _ = self._validity
        alpha, mach = np.abs(np.asarray(alpha_deg, float)), np.asarray(mach, float)
        return _outside(alpha, 0.0, alpha_max) | _outside(mach, mach_min, mach_max)

    def rate_derivatives(self, mach, x_cg=None) -> dict[str, Any]:
        """``CL_qhat``, ``CM_qhat``, ``Cl_phat``: the damping derivatives at zero rate per
        non-dimensional rate q̂ = q·d/(2V), p̂ = p·d/(2V) [1/rad], for consumers that want
        linear rate terms (DATCOM, JSBSim, RocketPy's LinearGenericSurface). CM_qhat is positive
        (restoring, the project's sign); a standard-convention C_mq is −CM_qhat."""
        scalar = _all_numbers(mach, x_cg)
        if scalar:
            if mach is None:
                _refuse_none(("mach",), (mach,))
            mach = float(mach)
            cg = self._cg if x_cg is None else float(x_cg)
            _check_finite(("mach", "x_cg"), (mach, cg))
        else:
            mach = _array("mach", mach)
            cg = self._cg if x_cg is None else _array("x_cg", x_cg)
        self._check(0.0, mach, 0.0, 0.0, None, math if scalar else np)
        lift, moment, roll = self._damping.derivatives(mach, cg)
        result = {"CL_qhat": lift, "CM_qhat": moment, "Cl_phat": roll}
        return result if scalar else _broadcast(result)

    def loads(
        self, alpha_deg, velocity, altitude, pitch_rate=0.0, roll_rate=0.0, x_cg=None
    ) -> dict[str, Any]:
        """``lift``, ``drag`` [N], ``pitching_moment``, ``rolling_moment`` [N·m], with ``mach``,
        ``dynamic_pressure`` [Pa] and ``density`` [kg/m³], at airspeed `velocity` [m/s] and
        geometric `altitude` [m] in the ICAO standard atmosphere. Every input must be finite
        (None only for `x_cg`): an :class:`EvaluationError` names the one that is not."""
        values = (alpha_deg, velocity, altitude, pitch_rate, roll_rate, x_cg)
        if _all_numbers(*values):
            xp = math
            try:
                a, v, h = float(alpha_deg), float(velocity), float(altitude)
                q, p = float(pitch_rate), float(roll_rate)
            except TypeError:
                _refuse_none(_LOAD_INPUTS[:5], values)
            cg = self._cg if x_cg is None else float(x_cg)
            if (a + v + h + q + p + cg) * 0.0 != 0.0:  # a NaN or ±inf (or an overflow)
                _check_finite(_LOAD_INPUTS, (a, v, h, q, p, cg))
        else:
            xp = np
            a, v, h, q, p = map(_array, _LOAD_INPUTS[:5], values[:5])
            cg = self._cg if x_cg is None else _array("x_cg", x_cg)
        velocity = v
        _check_positive(velocity, "velocity")
        air = standard_atmosphere(h)
        mach = velocity / air.speed_of_sound
        c = self._evaluate(a, mach, q, p, velocity, cg, xp)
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
        return result if xp is math else _broadcast(result)

    def _evaluate(self, alpha, mach, q, p, velocity, x_cg, xp) -> dict[str, Any]:
        """Eqs 1a–1d with `xp` = math (floats) or numpy (arrays); the formulas are shared."""
        self._check(alpha, mach, q, p, velocity, xp)
        lift, drag, moment = self._functions[xp is math]
        try:
            cl, cd, cm = lift(alpha, mach), drag(alpha, mach), moment(alpha, mach)
        except (ValueError, OverflowError, ZeroDivisionError) as e:  # a user formula's domain
            raise EvaluationError(
                f"a model formula of {self._source} is undefined at alpha = {alpha!r} deg, Mach "
                f"{mach!r} ({e})"
            ) from None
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
        limit = self._validity[3]
        if xp is math:
            outside = not 0.0 <= mach <= limit  # (True for NaN too)
            rates = q != 0 or p != 0
        else:
            outside = not bool(np.all((mach >= 0) & (mach <= limit)))
            rates = bool(np.any(q != 0) or np.any(p != 0))
        if outside:
            worst = mach if xp is math else mach[~((mach >= 0) & (mach <= limit))].flat[0]
            self._refuse_mach(float(worst))
        if rates and velocity is None:
            raise EvaluationError(
                "a non-zero pitch or roll rate needs the airspeed: pass velocity="
            )
        if velocity is not None:
            _check_positive(velocity, "velocity")  # (loads has checked it; coefficients has not)
        alpha_max, mach_min, mach_max, _ = self._validity
        alpha_beyond = _beyond(abs(alpha), 0.0, alpha_max, xp)
        mach_beyond = _beyond(mach, mach_min, mach_max, xp)
        if alpha_beyond or mach_beyond:
            self._warn(alpha_beyond, mach_beyond)

    def _refuse_mach(self, mach: float) -> None:
        limit = self._validity[3]
        if mach < 0:
            raise EvaluationError(f"Mach {mach!r} is negative")
        raise EvaluationError(
            f"Mach {mach!r} is above max_mach = {limit!r} of {self._source}: the modified "
            "Prandtl-Glauert models are not evaluated closer to Mach 1. To allow more, set "
            "model.max_mach (below 1) in config.yaml and rerun snakemake"
        )

    def _warn(self, alpha_beyond: bool, mach_beyond: bool) -> None:
        """One ExtrapolationWarning per model and quantity."""
        alpha_max, mach_min, mach_max, _ = self._validity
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


def _functions(document: Mapping[str, Any], params: dict[str, dict[str, float]]) -> tuple:
    """(for arrays, for floats): each a tuple of ``f(alpha, mach)`` for CL, CD, CM with the
    fitted parameters bound, from the model each coefficient names (a user expression as
    closures over NumPy or ``math``, :meth:`tvcaero.aero.expression.Expression.bind`; never
    eval)."""
    specs = {name: spec_of(name, document["coefficients"][name]) for name in MODELS}
    return tuple(
        tuple(_bound(specs[name], params[name], scalar) for name in MODELS)
        for scalar in (False, True)
    )


def _scattered(function, prediction, offset: float, form: float):
    """`function` times 1 + offset + form·σ_mf(α, M) (the model-form term only if the file has
    one)."""
    if prediction.model_form_percent == 0:
        factor = 1.0 + offset
        return lambda alpha, mach: function(alpha, mach) * factor

    def scaled(alpha, mach):
        grow = prediction.model_form(alpha, mach)
        value = function(alpha, mach) * (1.0 + offset + form * grow)
        return float(value) if isinstance(alpha, float) else value

    return scaled


def _bound(spec: ModelSpec, values: dict[str, float], scalar: bool):
    if spec.key == CUSTOM:
        return spec.function.bind(values, scalar)
    function = spec.function
    if spec.independent == ("alpha",):
        return lambda alpha, mach: function(alpha, **values)
    return lambda alpha, mach: function(alpha, mach, **values)


def _array(name: str, value) -> np.ndarray:
    """`value` as a float array, every element finite; an EvaluationError naming `name` if it
    is None, not numbers, or holds a NaN or an infinity."""
    if value is None:
        _refuse_none((name,), (value,))
    try:
        array = np.asarray(value, float)
    except (TypeError, ValueError) as e:
        raise EvaluationError(f"{name}: not a number or an array of numbers ({e})") from None
    finite = np.isfinite(array)
    if not finite.all():
        raise EvaluationError(
            f"{name} holds {float(array[~finite].flat[0])!r} ({np.count_nonzero(~finite)} of "
            f"{array.size} values not finite; a None in a list reads as nan): every input must "
            "be a finite number"
        )
    return array


def _refuse_none(names: tuple[str, ...], values: tuple) -> None:
    """Raise the EvaluationError for the first of `names` whose value is None."""
    name = next(n for n, v in zip(names, values, strict=False) if v is None)
    raise EvaluationError(f"{name} is None: pass a number (or an array of numbers)")


def _check_finite(names: tuple[str, ...], values: tuple) -> None:
    """Raise an EvaluationError naming the first of `values` that is NaN or infinite."""
    for name, value in zip(names, values, strict=True):
        if value is not None and not math.isfinite(value):
            raise EvaluationError(f"{name} is {value!r}: every input must be a finite number")


#: Python and NumPy scalar types: these take the fast scalar path and give floats back.
_NUMBER_TYPES = frozenset(
    (float, int, type(None), np.float64, np.float32, np.float16, np.int64, np.int32)
)


def _all_numbers(*values) -> bool:
    """True if every value is a Python number (or None): the fast scalar path applies."""
    return _NUMBER_TYPES.issuperset(map(type, values))


def _outside(value, low: float, high: float):
    """`value` (a float, or elementwise an array) outside [low, high] by more than the
    tolerance: the one test of the fitted range."""
    return (value < low - _RANGE_TOLERANCE) | (value > high + _RANGE_TOLERANCE)


def _beyond(value, low: float, high: float, xp) -> bool:
    """Any of `value` :func:`_outside` [low, high]."""
    return _outside(value, low, high) if xp is math else bool(np.any(_outside(value, low, high)))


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
    if found not in READABLE_SCHEMA_VERSIONS:
        raise CoefficientsFileError(
            f"{source}: schema_version {found!r}, but this tvcaero reads "
            f"{' or '.join(map(repr, READABLE_SCHEMA_VERSIONS))}; "
            "write the file again with this version (run `snakemake` in the project)"
        )
