"""Readers: a case's files, from any CFD source, to one record (:class:`~.record.CaseLoads`).

Each reader is a module with a ``NAME``, a cheap ``recognises(text)`` and
``read(files, settings, case)`` that turns the case's files it recognised into loads and
histories (:mod:`.record`). :func:`.dispatch.read_case` picks the reader of each file by its
content, reads them, and takes the window means of the histories once the convergence policy
has passed them. The reduction (:mod:`tvcaero.cases.reduce`) reads only the record, so a new
solver is a module here, listed in :data:`.dispatch.READERS`, and nothing else changes.

What a solver's export brings with it is known here too, not in the manifest: the manifest
asks :func:`row_exports` for a row's files in a solver's own layout (an OpenFOAM case folder)
and :func:`companions` for the files an export needs beside it (an SU2 history's cfg). Both
import a solver's module only for an export that can be one of its own (by its name: a folder
or a ``.dat`` file, a ``.csv``), because Snakemake reads the manifest while it parses the
workflow; this package itself imports nothing.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


def row_exports(export: Path, file: str, manifest: Path, line: int) -> tuple[Path, ...] | None:
    """The files of the manifest row (`file`, at `line` of `manifest`) whose export is
    `export`, when it is in a solver's own layout: an OpenFOAM case folder or force file
    (:func:`.openfoam_case.row_exports`); None for any other export."""
    if export.is_dir() or export.suffix == ".dat":
        from tvcaero.cases.readers import openfoam_case

        return openfoam_case.row_exports(export, file, manifest, line)
    return None


def companions(
    exports: Iterable[Path], configured: str | None, manifest: Path, line: int
) -> list[Path]:
    """The files, sorted, that the row's `exports` need beside them and do not list: an SU2
    history's cfg (:func:`.su2_config.config_of`; `configured` is ``exports.su2.config``)."""
    exports = list(exports)
    histories = [e for e in exports if e.suffix.lower() == ".csv"]
    if not histories:
        return []
    from tvcaero.cases.readers import su2_config

    found = {su2_config.config_of(e, configured, manifest, line) for e in histories}
    return sorted(found - {None, *exports})  # type: ignore[type-var]
