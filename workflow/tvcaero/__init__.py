"""tvcaero: aerodynamic models of actively controlled rockets from Ansys Fluent CFD.

The pipeline (a Snakemake workflow at the repository root) reads Fluent force and moment
reports (:mod:`tvcaero.cases.readers`), reduces each case to lift, drag and pitching moment and
their coefficients (:mod:`tvcaero.cases.reduce`), fits the modified Prandtl–Glauert regressions of
Negandhi et al. (:mod:`tvcaero.aero.models`, :mod:`tvcaero.fit.fitting`) and writes
``fits/coefficients.json`` (:mod:`tvcaero.fit.document`), the regression table
(:mod:`tvcaero.products.tables`) and the paper's figures (:mod:`tvcaero.products.figures`).

The evaluator, :class:`AeroModel` (:mod:`tvcaero.model.evaluator`), combines the fitted static
models with the damping terms from the fin geometry (:mod:`tvcaero.aero.damping`) for simulations.

Only the error classes are imported here, because Snakemake imports this package while it
parses the workflow and every job imports it: the other names are loaded on first use, and the
fitting and plotting modules load lmfit and matplotlib only when imported.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from tvcaero.errors import (
    CoefficientsFileError,
    ConfigError,
    FitError,
    FluentParseError,
    ManifestError,
    ReductionError,
    TvcaeroError,
)

if TYPE_CHECKING:
    from tvcaero.cases.manifest import Case, read_manifest
    from tvcaero.cases.readers.fluent_tables import Block, parse_blocks, read_blocks
    from tvcaero.model.evaluator import AeroModel, EvaluationError, ExtrapolationWarning
    from tvcaero.settings.config import load_settings

#: The public names defined in submodules, loaded on first use (``python -m
#: tvcaero.pipeline.publish``, the publish step, then imports neither NumPy nor importlib.metadata).
_LAZY = {
    "AeroModel": "model.evaluator",
    "EvaluationError": "model.evaluator",
    "ExtrapolationWarning": "model.evaluator",
    "Block": "cases.readers.fluent_tables",
    "parse_blocks": "cases.readers.fluent_tables",
    "read_blocks": "cases.readers.fluent_tables",
    "Case": "cases.manifest",
    "read_manifest": "cases.manifest",
    "load_settings": "settings.config",
}


def __getattr__(name: str):
    if name == "__version__":
        from tvcaero.version import version

        return version()
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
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
