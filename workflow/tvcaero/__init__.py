"""tvcaero: aerodynamic models of actively controlled rockets from Ansys Fluent CFD.

The pipeline (a Snakemake workflow at the repository root) reads Fluent force and moment
reports (:mod:`tvcaero.readers`), reduces each case to lift, drag and pitching moment and their
coefficients (:mod:`tvcaero.reduce`), fits the modified Prandtl–Glauert regressions of
Negandhi et al. (:mod:`tvcaero.models`, :mod:`tvcaero.fitting`) and writes
``fits/coefficients.json`` (:mod:`tvcaero.document`), the regression table
(:mod:`tvcaero.tables`) and the paper's figures (:mod:`tvcaero.figures`).

The evaluator, :class:`AeroModel` (:mod:`tvcaero.model`), combines the fitted static models
with the damping terms from the fin geometry (:mod:`tvcaero.damping`) for simulations.

Only the error classes are imported here, because Snakemake imports this package while it
parses the workflow and every job imports it: the other names are loaded on first use, and the
fitting and plotting modules load lmfit and matplotlib only when imported.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from .errors import (
    CoefficientsFileError,
    ConfigError,
    FitError,
    FluentParseError,
    ManifestError,
    ReductionError,
    TvcaeroError,
)

if TYPE_CHECKING:
    from .config import load_settings
    from .manifest import Case, read_manifest
    from .model import AeroModel, EvaluationError, ExtrapolationWarning
    from .readers.fluent_tables import Block, parse_blocks, read_blocks

#: The public names defined in submodules, loaded on first use (``python -m tvcaero.publish``,
#: the publish step, then imports neither NumPy nor importlib.metadata).
_LAZY = {
    "AeroModel": "model",
    "EvaluationError": "model",
    "ExtrapolationWarning": "model",
    "Block": "readers.fluent_tables",
    "parse_blocks": "readers.fluent_tables",
    "read_blocks": "readers.fluent_tables",
    "Case": "manifest",
    "read_manifest": "manifest",
    "load_settings": "config",
}


def __getattr__(name: str):
    if name == "__version__":
        from .version import version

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
