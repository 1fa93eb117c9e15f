"""tvcaero: aerodynamic models of actively controlled rockets from Ansys Fluent CFD.

The pipeline (a Snakemake workflow at the repository root) reads Fluent force and moment
reports (:mod:`tvcaero.fluent`), reduces each case to lift, drag and pitching moment and their
coefficients (:mod:`tvcaero.reduce`), fits the modified Prandtl–Glauert regressions of
Negandhi et al. (:mod:`tvcaero.models`, :mod:`tvcaero.fitting`) and writes
``fits/coefficients.json`` (:mod:`tvcaero.export`), the regression table
(:mod:`tvcaero.tables`) and the paper's figures (:mod:`tvcaero.figures`).

The evaluator, :class:`AeroModel` (:mod:`tvcaero.model`), combines the fitted static models
with the damping terms from the fin geometry (:mod:`tvcaero.damping`) for simulations.

Only light modules are imported here, because Snakemake imports this package while it parses
the workflow: :class:`AeroModel` is loaded on first use, and the fitting and plotting modules
load lmfit and matplotlib only when imported.
"""

from importlib.metadata import PackageNotFoundError, version

from .config import load_settings
from .errors import (
    CoefficientsFileError,
    ConfigError,
    FitError,
    FluentParseError,
    ManifestError,
    ReductionError,
    TvcaeroError,
)
from .fluent import Block, parse_blocks, read_blocks
from .manifest import Case, read_manifest

try:
    __version__ = version("tvcaero")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0+unknown"


def __getattr__(name: str):
    if name in ("AeroModel", "EvaluationError", "ExtrapolationWarning"):
        from . import model

        return getattr(model, name)
    raise AttributeError(f"module 'tvcaero' has no attribute {name!r}")


__all__ = [
    "AeroModel",
    "Block",
    "Case",
    "CoefficientsFileError",
    "ConfigError",
    "EvaluationError",
    "ExtrapolationWarning",
    "FitError",
    "FluentParseError",
    "ManifestError",
    "ReductionError",
    "TvcaeroError",
    "__version__",
    "load_settings",
    "parse_blocks",
    "read_blocks",
    "read_manifest",
]
