"""The coefficients file, ``fits/coefficients.json``: what other tools read, built and read here.

Built from the typed settings (:mod:`tvcaero.settings.config`) and the fit results, as plain values
only (no pickles), and checked against the published schema (package data,
``tvcaero/data/coefficients.schema.json``) before it is written. The document says in words
what every number means: units, reference quantities, signs, the fitted range and where each
input came from.
"""

from __future__ import annotations

import codecs
import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tvcaero.aero import damping
from tvcaero.aero.damping import FinGeometry
from tvcaero.aero.models import CUSTOM, MODELS, denominator_zero, spec_of, symmetry
from tvcaero.errors import CoefficientsFileError
from tvcaero.files import package_data
from tvcaero.settings.config import _text

if TYPE_CHECKING:  # the evaluator imports this module: keep lmfit out of its imports
    from tvcaero.fit.fitting import FitResult
    from tvcaero.fit.quality import Verdict
    from tvcaero.settings.config import (
        ConvergencePolicy,
        DampingOptions,
        FitSettings,
        Geometry,
        ModelSettings,
        Reference,
    )

SCHEMA_VERSION = "1.4.0"
#: The versions this tvcaero reads. 1.1.0 files have no ``validity.max_mach``: they are read
#: with :data:`DEFAULT_MAX_MACH`, the config default, and checked against it like a new file.
#: Files before 1.3.0 have no intervals and no ``ensemble``: they evaluate as before, but
#: :meth:`tvcaero.model.evaluator.AeroModel.sample` needs a 1.3.0 file or newer. 1.3.0 files carry
#: the retired per-parameter ``determined`` flag (1.4.0: ``identifiable`` and ``significant``) and
#: counted α = 0 in the variances of C_L and C_M: they are read and sampled as they are.
READABLE_SCHEMA_VERSIONS = ("1.1.0", "1.2.0", "1.3.0", SCHEMA_VERSION)
#: What the relative errors of a coefficient are measured on (``error_definition``).
ERROR_DEFINITION = (
    "mre_percent = mean over the n_error_points cases of 100*|fit - data|/|data|: every case "
    "with data != 0, except, for a model odd in alpha (CL, CM), alpha = 0, where the model is 0 "
    "whatever its parameters. Those cases are also left out of n_fit_points, the n of every "
    "variance, interval, F-test, AICc/BIC and the bootstrap: they carry no information about "
    "the parameters"
)
#: config ``model.max_mach`` when it is not set, and the limit of files older than 1.2.0.
DEFAULT_MAX_MACH = 0.9
#: The deepest nesting of objects and arrays a coefficients file has (coefficients → CL →
#: covariance → row is 5 levels below the document) with room to grow; deeper is refused before
#: anything recurses into it.
MAX_NESTING = 8
COEFFICIENTS_SCHEMA = package_data("coefficients.schema.json")

#: The libraries whose versions can change the products' bytes (fits, tables, figures).
PROVENANCE_PACKAGES = ("lmfit", "matplotlib", "numpy", "pandas", "scipy")

CONVENTIONS = {
    "alpha": "angle of attack [deg]; positive tilts the flow toward the lift direction",
    "lift": "CL: force normal to the freestream, positive in the lift direction",
    "drag": "CD: force along the freestream, positive downstream (wind axes, not body axial)",
    "pitching_moment": (
        "CM: moment about reference.moment_center, about the axis freestream x lift; positive "
        "when it restores toward alpha = 0 (nose down for positive alpha), the paper's sign. "
        "Standard body-axis consumers (RocketPy, JSBSim, DATCOM: Cm positive nose up) use -CM"
    ),
    "normalisation": "CL = L/(q S_ref), CD = D/(q S_ref), CM = M/(q S_ref d), q = 0.5 gamma p M^2",
    "rates": (
        "pitch rate q and roll rate p in rad/s; CM_q is positive (restoring) for a positive "
        "(nose-up) q; the roll-damping term Cl_p has the sign opposite to p (the rolling moment "
        "opposes the roll, whichever roll direction p counts as positive). The rate terms use "
        "the same S_ref and d as the static coefficients"
    ),
    "negative_alpha": (
        "the fits use alpha >= 0; for negative alpha the models are extended by symmetry: "
        "CL and CM are odd in alpha, CD is even (its formula uses abs(alpha), and the C term of "
        "CM uses C*abs(alpha))"
    ),
}


def coefficients_document(
    fits: dict[str, FitResult],
    cases: list[dict[str, Any]],
    *,
    reference: Reference,
    geometry: Geometry,
    damping: DampingOptions,
    half_domain: bool,
    convergence: ConvergencePolicy,
    model: ModelSettings,
    quality: dict[str, Any] | None = None,
    model_form_percent: float = 0.0,
) -> dict[str, Any]:
    """The coefficients document for `fits`, fitted to `cases` (the per-case records), with the
    damping inputs (:func:`dynamic_block`), the convergence policy `convergence` (``window``,
    ``max_relative_drift``, ``on_failure``: plain data), config ``model.max_mach``, the
    highest Mach number the evaluator accepts, and the quality gates' verdicts `quality`
    (:func:`quality_block`; the pipeline always gives it)."""
    document = {
        "schema_version": SCHEMA_VERSION,
        "description": (
            "Static aerodynamic coefficient models fitted to CFD cases by tvcaero "
            "(modified Prandtl-Glauert regressions of Negandhi et al., Eqs 3, 4 and 6)"
        ),
        "variables": {
            "alpha": {"unit": "deg", "description": "angle of attack"},
            "mach": {"unit": "1", "description": "freestream Mach number, subsonic"},
        },
        "coefficients": {name: _coefficient(fits[name], model_form_percent) for name in MODELS},
        "reference": reference_block(reference),
        "dynamic": dynamic_block(geometry, damping),
        "conventions": CONVENTIONS,
        "validity": validity_block(cases, model.max_mach),
        "provenance": provenance_block(cases, half_domain, convergence),
    }
    document["joint_ensemble"] = joint_block(fits, cases)
    if quality is not None:
        document["quality"] = quality
    return document


def joint_block(fits: dict[str, FitResult], cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Row i of the three ensembles is one joint draw (:func:`tvcaero.fit.uncertainty.joint_draws`):
    the correlation across rows of C_Nα and C_mα at α = 0 per Mach number of the cases
    (:func:`tvcaero.fit.uncertainty.slope_correlation`), what a static-margin study needs."""
    from tvcaero.fit.uncertainty import slope_correlation

    machs = sorted({float(c["mach"]) for c in cases})
    parts = [(fits[n].spec, fits[n].ensemble.values) for n in ("CL", "CD", "CM")]
    return {
        "mach": machs,
        "corr_CN_alpha_CM_alpha": slope_correlation(*parts, machs),
        "note": (
            "row i of every coefficient's ensemble is one joint draw (the same resampled "
            "cases): draw rows, not coefficients, independently. corr_CN_alpha_CM_alpha: the "
            "correlation across rows of dCN/dalpha (CN = CL cos alpha + CD sin alpha) and "
            "dCM/dalpha at alpha = 0, per Mach number"
        ),
    }


def quality_block(fit: FitSettings, verdicts: Mapping[str, Verdict]) -> dict[str, Any]:
    """The quality gates (:mod:`tvcaero.fit.quality`): their settings, and per coefficient its MRE,
    whether it passed, and its largest leave-one-out errors (the likely outliers)."""
    from tvcaero.aero.models import resolve
    from tvcaero.fit.quality import mach_parameters

    def listed(outliers):
        return [
            {"case": o.case, "file": o.file, "loo_percent": o.loo_percent, "t": o.t}
            for o in outliers
        ]

    models = {name: getattr(fit.models, name) for name in verdicts}
    needed = [mach_parameters(resolve(name, m)) + 1 for name, m in models.items()]
    return {
        "max_mre_percent": fit.quality.max_mre_percent,
        "on_failure": fit.quality.on_failure,
        "max_alpha_deg": fit.max_alpha_deg,
        "min_mach_numbers": max(needed),
        "outlier_false_alarm": fit.quality.outlier_false_alarm,
        "passed": all(v.passed for v in verdicts.values()),
        "coefficients": {
            name: {
                "verdict": "pass" if v.passed else "fail",
                "mre_percent": v.mre_percent,
                "largest_loo_errors": listed(v.outliers),
                "outlier_threshold": v.threshold,
                "largest_abs_t": v.largest_t,
                "flagged": listed(v.flagged),
            }
            for name, v in verdicts.items()
        },
        "note": (
            "verdict fail: the fit's mean relative error exceeds max_mre_percent, or a case's "
            "externally studentised relative residual t is beyond outlier_threshold (flagged), "
            "published only because on_failure is warn. largest_loo_errors: the cases the fit "
            "to the other cases predicts worst (|data - prediction|), with "
            "100*(prediction - data)/|data|, and t; fits/cases.csv has every case's residual "
            "and leave-one-out error"
        ),
    }


def quantity(value: float | Sequence[float], unit: str, **about: str) -> dict[str, Any]:
    """A value [SI] as the document gives it: the value (a list for a point), its unit, the
    value's canonical text (:func:`tvcaero.settings.config._text`, what config.yaml meant) and
    `about` (``symbol``, ``frame``)."""
    if isinstance(value, Sequence):
        return {
            "value": list(value),
            "unit": unit,
            "as_configured": [_text(c, unit) for c in value],
            **about,
        }
    return {"value": value, "unit": unit, "as_configured": _text(value, unit), **about}


def reference_block(reference: Reference) -> dict[str, Any]:
    """S_ref, d and the moment centre (export coordinates) with their units."""
    return {
        "area": quantity(reference.area, "m^2", symbol="S_ref"),
        "length": quantity(reference.length, "m", symbol="d"),
        "moment_center": quantity(
            reference.moment_center, "m", frame="the CFD export's coordinates"
        ),
    }


def validity_block(cases: list[dict[str, Any]], max_mach: float) -> dict[str, Any]:
    """The fitted range of α and Mach (that of `cases`) and the evaluator's limit `max_mach`."""
    alphas = [c["alpha_deg"] for c in cases]
    machs = [c["mach"] for c in cases]
    return {
        "alpha_deg": {"min": min(alphas), "max": max(alphas)},
        "mach": {"min": min(machs), "max": max(machs)},
        "max_mach": max_mach,
        "note": (
            "the fitted range; outside it the models are extrapolations. No Mach number "
            "above max_mach (config model.max_mach) is evaluated"
        ),
    }


def provenance_block(
    cases: list[dict[str, Any]], half_domain: bool, convergence: ConvergencePolicy
) -> dict[str, Any]:
    """Where the numbers came from: the versions that made them, the fit, the convergence
    check and the SHA-256 of every case's inputs."""
    from tvcaero.version import version

    return {
        "tvcaero_version": version(),
        "packages": {p: metadata.version(p) for p in PROVENANCE_PACKAGES},
        "fit_method": (
            "unweighted least squares on the coefficients: the built-in models solved exactly by "
            "variable projection (the linear parameters by a linear solve, the denominator "
            "parameter searched in t = 1/(1 + B) on [1e-4, 1], i.e. 0 <= B <= 9999), a user "
            "expression by lmfit leastsq"
        ),
        "half_domain": half_domain,
        "convergence": convergence_summary(cases, convergence),
        "inputs": [{"case": c["case"], "file": c["file"], "sha256": c["sha256"]} for c in cases],
        "example_data": example_data_block(cases),
    }


def example_data_block(cases: list[dict[str, Any]]) -> dict[str, Any]:
    """Whether the cases are reconstructed data rather than CFD: the cases whose files start
    with the comment line ``# reconstructed CFD``
    (:data:`tvcaero.cases.readers.dispatch.RECONSTRUCTED_MARK`), as the bundled example's do, found
    by the reader."""
    marked = [c["file"] for c in cases if c.get("reconstructed", False) is True]
    if not marked:
        note = "no input is marked '# reconstructed CFD': the cases are taken as CFD results"
    else:
        note = (
            "the inputs marked '# reconstructed CFD' are not CFD results: they are the bundled "
            "example (tvcaero example), built so that the paper's Table 2 parameters are their "
            "exact least-squares optimum, to verify the fitting code (cfd_exports/README.md)"
        )
    return {"reconstructed": bool(marked), "cases": marked, "note": note}


DAMPING_FORMULAS = {
    "CN_alpha_fins": (
        "2*pi*(s**2/S_ref) / (1 + sqrt(1 + ((1 - mach**2) * (s**2/(A_fin*cos(sweep_mid_chord)))**2)"
        "))  [1/rad]; times N/2 if options.fin_count_factor; times 1 + r_t/(s + r_t) if "
        "options.body_interference (corrected paper Eq 11)"
    ),
    "x_AC": "x_l - c_r + y_bar*x_t/s + c_bar/4 - x_cg  [m] (corrected paper Eq 9)",
    "alpha_q": "atan(q*x_AC/V)  [rad], q in rad/s, V in m/s (paper Eq 10)",
    "CL_q": "CN_alpha_fins * alpha_q (paper Eq 12)",
    "CM_q": "(x_AC/d) * CL_q; positive (restoring) for a nose-up q (paper Eq 13)",
    "Cl_p": (
        "-(2*pi/sqrt(1 - mach**2)) * N * p * roll_damping_sum / (S_ref*d*V); opposes p "
        "(corrected paper Eq 14, referenced to S_ref*d: half the paper's (S_ref/2)*d value)"
    ),
    "totals": "CL_total = CL + CL_q; CD_total = CD; CM_total = CM + CM_q; Cl_total = Cl_p "
    "(paper Eqs 1a-1d)",
}


def dynamic_block(geometry: Geometry, options: DampingOptions) -> dict[str, Any]:
    """The damping inputs: fin geometry [m], options, derived constants and formulas, so that a
    consumer needs nothing but the JSON to evaluate Eqs 7–14."""
    fins = geometry.fins
    lengths = {f.name: quantity(getattr(fins, f.name), "m") for f in dataclasses.fields(fins)[1:]}
    nose_tip = quantity(
        geometry.nose_tip,
        "m",
        frame="the CFD export's coordinates; cg_from_nose is derived from it and "
        "reference.moment_center along the freestream direction at alpha = 0",
    )
    return {
        "geometry": {
            "fin_count": fins.fin_count,
            "nose_tip": nose_tip,
            **lengths,
            "cg_from_nose": quantity(geometry.cg_from_nose, "m"),
        },
        "options": dataclasses.asdict(options),
        "derived": _derived(fins, geometry.cg_from_nose),
        "formulas": DAMPING_FORMULAS,
        "reference": "every coefficient uses reference.area (S_ref) and reference.length (d)",
    }


def _derived(fins: FinGeometry, cg_from_nose: float) -> dict[str, Any]:
    """The constants of Eqs 7–14 that follow from the fin set and x_CG alone."""
    return {
        "taper_ratio": {"value": fins.taper_ratio, "unit": "1", "symbol": "lambda"},
        "fin_area": {"value": fins.fin_area, "unit": "m^2", "symbol": "A_fin"},
        "mac_spanwise_position": {
            "value": damping.mac_spanwise_position(fins.span, fins.taper_ratio),
            "unit": "m",
            "symbol": "y_bar",
        },
        "mean_aerodynamic_chord": {
            "value": damping.mean_aerodynamic_chord(fins.root_chord, fins.taper_ratio),
            "unit": "m",
            "symbol": "c_bar",
        },
        "aerodynamic_center_arm": {
            "value": damping.aerodynamic_center_arm(fins, cg_from_nose),
            "unit": "m",
            "symbol": "x_AC",
            "note": "from the CG at cg_from_nose aft to the fins' aerodynamic centre",
        },
        "mid_chord_sweep": {
            "value": math.degrees(damping.mid_chord_sweep(fins)),
            "unit": "deg",
            "symbol": "sweep_mid_chord",
        },
        "roll_damping_sum": {
            "value": damping.roll_damping_sum(fins),
            "unit": "m^4",
            "symbol": "roll_damping_sum",
        },
    }


def fin_set(document: Mapping[str, Any]) -> FinGeometry:
    """The fin set [m] of a (validated) coefficients document."""
    geometry = document["dynamic"]["geometry"]
    lengths = {f.name: geometry[f.name]["value"] for f in dataclasses.fields(FinGeometry)[1:]}
    return FinGeometry(fin_count=int(geometry["fin_count"]), **lengths)


def convergence_summary(cases: list[dict[str, Any]], settings: ConvergencePolicy) -> dict[str, Any]:
    """The convergence check over the cases: settings, how many had report-file histories,
    which were kept although unconverged, and the largest drift."""
    checked = [c for c in cases if c["convergence"]]
    drifts = [s["drift"] for c in checked for s in c["convergence"].values()]
    return {
        "window": settings.window,
        "max_relative_drift": settings.max_relative_drift,
        "on_failure": settings.on_failure,
        "cases_with_histories": len(checked),
        "unconverged_cases": [c["case"] for c in checked if not c["converged"]],
        "largest_drift": max(drifts) if drifts else None,
    }


def _coefficient(fit: FitResult, model_form_percent: float) -> dict[str, Any]:
    from scipy import stats

    from tvcaero.fit.uncertainty import PREDICTION_METHOD

    spec = fit.spec
    return {
        "model": fit.model,
        "formula": fit.formula,
        "equation": spec.equation,
        "symmetry": symmetry(spec),
        "parameters": {
            p: {
                "value": fit.values[p],
                "stderr": fit.stderr[p],
                "unit": spec.parameter_units[p],
                "interval_95": list(fit.interval_95[p]),
                "at_bound": fit.at_bound[p],
                "identifiable": fit.identifiable[p],
                "significant": fit.significant[p],
            }
            for p in spec.parameters
        },
        "interval_method": fit.interval_method,
        "covariance": fit.covariance,
        "correlation": fit.correlation,
        "parameter_order": list(spec.parameters),
        "n_points": fit.n_points,
        "mre_percent": fit.mre_percent,
        "max_relative_error_percent": fit.max_relative_error_percent,
        "n_fit_points": fit.n_fit_points,
        "n_error_points": fit.n_error_points,
        "error_excludes": fit.error_excludes,
        "error_definition": ERROR_DEFINITION,
        "nfev": fit.nfev,
        "convergence": fit.convergence.as_dict(),
        "ensemble": fit.ensemble.as_dict(),
        "prediction": {
            "relative_scatter": fit.relative_scatter,
            "dof": fit.scatter_dof,
            "t_95": float(stats.t.ppf(0.975, max(fit.scatter_dof, 1))),
            "model_form_percent": model_form_percent,
            "method": PREDICTION_METHOD,
        },
    }


def validate_coefficients(document: Any, source: str = "coefficients document") -> None:
    """Raise :class:`CoefficientsFileError` listing every way `document` breaks the schema, or
    naming what a schema cannot check: a number that is not finite, nesting deeper than
    :data:`MAX_NESTING`, a fitted range outside [0, max_mach], a Prandtl–Glauert denominator
    with a zero at or below max_mach."""
    import jsonschema

    _check_numbers(document, source)
    schema = json.loads(COEFFICIENTS_SCHEMA.read_text())
    errors = sorted(
        jsonschema.Draft202012Validator(schema).iter_errors(document), key=lambda e: list(e.path)
    )
    if errors:
        listed = "\n".join(
            f"  - {'/'.join(map(str, e.path)) or '(top level)'}: {e.message}" for e in errors
        )
        raise CoefficientsFileError(
            f"{source} does not match {COEFFICIENTS_SCHEMA.name} (schema version "
            f"{SCHEMA_VERSION}):\n{listed}"
        )
    _check_ranges(document, source)
    _check_poles(document, source)


def max_mach(document: dict[str, Any]) -> float:
    """The highest Mach number `document` may be evaluated at (schema 1.1.0: the default)."""
    return document["validity"].get("max_mach", DEFAULT_MAX_MACH)


def _check_numbers(document: Any, source: str) -> None:
    """Every number finite, nothing nested deeper than :data:`MAX_NESTING` (an iterative walk:
    a deep document must not raise RecursionError here)."""
    bad = []
    stack = [(document, ())]
    while stack:
        value, path = stack.pop()
        if isinstance(value, float) and not math.isfinite(value):
            bad.append(f"  - {'/'.join(path)}: {value!r}")
        elif isinstance(value, dict | list):
            if len(path) >= MAX_NESTING:
                raise CoefficientsFileError(_too_deep(source, f"more than {MAX_NESTING}"))
            items = value.items() if isinstance(value, dict) else enumerate(value)
            stack.extend((item, (*path, str(key))) for key, item in items)
    if bad:
        raise CoefficientsFileError(
            f"{source}: numbers that are not finite (a coefficients file holds finite numbers "
            "only; JSON has no NaN or Infinity):\n" + "\n".join(sorted(bad))
        )


def _too_deep(source: object, levels: str) -> str:
    return (
        f"{source}: objects and arrays nested {levels} levels deep; a coefficients file has at "
        f"most {MAX_NESTING}: this is not a tvcaero coefficients file"
    )


def _check_ranges(document: dict[str, Any], source: str) -> None:
    """The fitted ranges are ranges, and the Mach range lies in [0, max_mach]."""
    validity = document["validity"]
    limit = max_mach(document)
    for name in ("alpha_deg", "mach"):
        low, high = validity[name]["min"], validity[name]["max"]
        if low > high:
            raise CoefficientsFileError(
                f"{source}: validity/{name}: min {low!r} is above max {high!r}"
            )
    low, high = validity["mach"]["min"], validity["mach"]["max"]
    if low < 0 or high > limit:
        raise CoefficientsFileError(
            f"{source}: validity/mach: the fitted range {low!r} to {high!r} leaves [0, "
            f"max_mach = {limit!r}]: set config model.max_mach (below 1) at or above the "
            "highest Mach of the CFD cases and rerun snakemake"
        )


def _check_poles(document: dict[str, Any], source: str) -> None:
    """No Prandtl–Glauert denominator B + √(1 − M²) (Eqs 3, 6) is zero for M in [0, max_mach],
    neither the fit's nor any ensemble row's: the model would be infinite there and change sign
    beyond."""
    limit = max_mach(document)
    for name in MODELS:
        spec = _spec(document, name, source)
        if spec.key == CUSTOM:
            _check_custom(document, name, spec, limit, source)
        if spec.denominator is None:
            continue
        coefficient = document["coefficients"][name]
        found = [(coefficient["parameters"][spec.denominator]["value"], "")]
        ensemble = coefficient.get("ensemble")
        if ensemble and spec.denominator in ensemble["parameters"]:
            column = ensemble["parameters"].index(spec.denominator)
            found += [
                (row[column], f" in ensemble row {i}") for i, row in enumerate(ensemble["values"])
            ]
        for b, where in found:
            zero = denominator_zero(spec, b, limit)
            if zero is not None:
                raise CoefficientsFileError(
                    f"{source}: coefficients/{name}: the denominator of {spec.equation} is zero "
                    f"at {zero} ({spec.denominator} = {b!r}{where}; it stays positive for "
                    f"{spec.denominator} >= 0), inside the range [0, max_mach = {limit!r}] the "
                    f"model may be evaluated in: {name} is infinite there. Check the fit (the "
                    "CFD cases), choose another model in config fit.models, or set config "
                    "model.max_mach lower and rerun snakemake"
                )


def _spec(document: dict[str, Any], name: str, source: str):
    """The model of coefficient `name` (:func:`tvcaero.aero.models.spec_of`), its parameters those
    the document gives; a CoefficientsFileError for an unknown model or a bad formula."""
    block = document["coefficients"][name]
    try:
        spec = spec_of(name, block)
    except (KeyError, ValueError) as e:
        raise CoefficientsFileError(
            f"{source}: coefficients/{name}: model {block.get('model')!r} with formula "
            f"{block['formula']!r} cannot be evaluated ({e})"
        ) from None
    if set(spec.parameters) != set(block["parameters"]):
        raise CoefficientsFileError(
            f"{source}: coefficients/{name}: the parameters {sorted(block['parameters'])} are "
            f"not those of its model {spec.key} ({', '.join(spec.parameters)})"
        )
    return spec


#: Where a user expression is checked for finite values: Mach on [0, max_mach] at these α.
_CHECK_MACH_POINTS = 2001


def _check_custom(document: dict[str, Any], name: str, spec, limit: float, source: str) -> None:
    """A user expression has no known denominator: refuse one that is not finite on a dense
    Mach grid over [0, max_mach] at the fitted range's α (a pole between grid points can
    escape this check; the built-in candidates are checked exactly)."""
    import numpy as np

    values = {p: v["value"] for p, v in document["coefficients"][name]["parameters"].items()}
    validity = document["validity"]["alpha_deg"]
    alpha = np.array([validity["min"], validity["max"], 0.5 * (validity["min"] + validity["max"])])
    mach = np.linspace(0.0, limit, _CHECK_MACH_POINTS)
    with np.errstate(all="ignore"):
        result = spec.function(alpha[:, None], mach[None, :], **values)
    bad = ~np.isfinite(np.broadcast_to(result, (alpha.size, mach.size)))
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise CoefficientsFileError(
            f"{source}: coefficients/{name}: the formula {spec.formula!r} is not finite at "
            f"alpha = {alpha[i]:g} deg, Mach {mach[j]:.6g} (within max_mach = {limit!r}); "
            "check the expression in config fit.models and the fit"
        )


def load_json(path: str | Path) -> Any:
    """Read a JSON file, with one :class:`CoefficientsFileError` naming it if it is not UTF-8
    JSON (RFC 8259: a BOM is ignored): binary, UTF-16, broken or too deeply nested."""
    data = Path(path).read_bytes()
    if b"\x00" in data or data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise CoefficientsFileError(
            f"{path}: not a text file in UTF-8 (it has NUL bytes or a UTF-16 byte-order mark: "
            "binary, or UTF-16 text); JSON files are UTF-8"
        )
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise CoefficientsFileError(
            f"{path}, line {line}: not UTF-8 text (byte {e.start} is {data[e.start]:#04x}): "
            "binary, or another encoding; JSON files are UTF-8"
        ) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise CoefficientsFileError(f"{path}, line {e.lineno}: not valid JSON ({e.msg})") from e
    except RecursionError:
        raise CoefficientsFileError(_too_deep(path, "too many")) from None
