"""tvcaero: aerodynamic models of actively controlled rockets from Ansys Fluent CFD.

The pipeline (a Snakemake workflow at the repository root) reads Fluent force and moment
reports (:mod:`tvcaero.fluent`), reduces each case to lift, drag and pitching moment and their
coefficients (:mod:`tvcaero.reduce`), fits the modified Prandtl–Glauert regressions of
Negandhi et al. (:mod:`tvcaero.models`, :mod:`tvcaero.fitting`) and writes
``fits/coefficients.json`` (:mod:`tvcaero.export`), the regression table
(:mod:`tvcaero.tables`) and the paper's figures (:mod:`tvcaero.figures`).

Only light modules are imported here, because Snakemake imports this package while it parses
the workflow; the fitting and plotting modules load lmfit and matplotlib when imported.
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

__all__ = [
    "Block",
    "Case",
    "CoefficientsFileError",
    "ConfigError",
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
