"""The coefficients file, ``fits/coefficients.json``: what other tools read.

Built from plain values only (no pickles) and checked against the published schema,
``workflow/schemas/coefficients.schema.json``, before it is written. The document says in words
what every number means: units, reference quantities, signs, the fitted range and where each
input came from.
"""

from __future__ import annotations

import json
from importlib import metadata
from pathlib import Path
from typing import Any

from .config import SCHEMA_DIR
from .errors import CoefficientsFileError
from .fitting import FitResult
from .models import MODELS

SCHEMA_VERSION = "1.0.0"
COEFFICIENTS_SCHEMA = SCHEMA_DIR / "coefficients.schema.json"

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
    "negative_alpha": (
        "the fits use alpha >= 0; for negative alpha the models are extended by symmetry: "
        "CL and CM are odd in alpha, CD is even (its formula uses abs(alpha), and the C term of "
        "CM uses C*abs(alpha))"
    ),
}


def coefficients_document(
    fits: dict[str, FitResult],
    cases: list[dict[str, Any]],
    reference: dict[str, Any],
    reference_text: dict[str, Any],
    half_domain: bool,
) -> dict[str, Any]:
    """The coefficients document for `fits`, fitted to `cases` (the per-case records)."""
    alphas = [c["alpha_deg"] for c in cases]
    machs = [c["mach"] for c in cases]
    return {
        "schema_version": SCHEMA_VERSION,
        "description": (
            "Static aerodynamic coefficient models fitted to CFD cases by tvcaero "
            "(modified Prandtl-Glauert regressions of Negandhi et al., Eqs 3, 4 and 6)"
        ),
        "variables": {
            "alpha": {"unit": "deg", "description": "angle of attack"},
            "mach": {"unit": "1", "description": "freestream Mach number, subsonic"},
        },
        "coefficients": {name: _coefficient(fits[name]) for name in MODELS},
        "reference": {
            "area": {
                "value": reference["area"],
                "unit": "m^2",
                "as_configured": reference_text["area"],
                "symbol": "S_ref",
            },
            "length": {
                "value": reference["length"],
                "unit": "m",
                "as_configured": reference_text["length"],
                "symbol": "d",
            },
            "moment_center": {
                "value": list(reference["moment_center"]),
                "unit": "m",
                "as_configured": reference_text["moment_center"],
                "frame": "the CFD export's coordinates",
            },
        },
        "conventions": CONVENTIONS,
        "validity": {
            "alpha_deg": {"min": min(alphas), "max": max(alphas)},
            "mach": {"min": min(machs), "max": max(machs)},
            "note": "the fitted range; outside it the models are extrapolations",
        },
        "provenance": {
            "tvcaero_version": _version("tvcaero"),
            "packages": {p: _version(p) for p in PROVENANCE_PACKAGES},
            "fit_method": "lmfit leastsq, unweighted, on the coefficients",
            "half_domain": half_domain,
            "inputs": [
                {"case": c["case"], "file": c["file"], "sha256": c["sha256"]} for c in cases
            ],
        },
    }


def _coefficient(fit: FitResult) -> dict[str, Any]:
    spec = MODELS[fit.name]
    return {
        "formula": spec.formula,
        "equation": spec.equation,
        "symmetry": "odd in alpha" if spec.odd_in_alpha else "even in alpha",
        "parameters": {
            p: {"value": fit.values[p], "stderr": fit.stderr[p], "unit": spec.parameter_units[p]}
            for p in spec.parameters
        },
        "covariance": fit.covariance,
        "correlation": fit.correlation,
        "parameter_order": list(spec.parameters),
        "n_points": fit.n_points,
        "mre_percent": fit.mre_percent,
        "max_relative_error_percent": fit.max_relative_error_percent,
        "n_error_points": fit.n_error_points,
        "error_excludes": fit.error_excludes,
        "nfev": fit.nfev,
    }


def validate_coefficients(document: Any, source: str = "coefficients document") -> None:
    """Raise :class:`CoefficientsFileError` listing every way `document` breaks the schema."""
    import jsonschema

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


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "unknown"


def load_json(path: str | Path) -> Any:
    """Read a JSON file, with a :class:`CoefficientsFileError` naming it if it is not JSON."""
    try:
        return json.loads(Path(path).read_text())
    except json.JSONDecodeError as e:
        raise CoefficientsFileError(f"{path}, line {e.lineno}: not valid JSON ({e.msg})") from e
