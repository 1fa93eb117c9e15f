"""The reader of each file of a case, by its content, and the case's record from all of them
(:func:`read_case`): the registry of readers (:data:`READERS`) and the mark of the bundled
example's files (:data:`RECONSTRUCTED_MARK`)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from tvcaero.cases.readers import fluent_reports, fluent_tables, openfoam, su2
from tvcaero.cases.readers.record import CaseLoads, History, Load, Stated
from tvcaero.cases.readers.text import decode
from tvcaero.errors import ReductionError

if TYPE_CHECKING:
    from tvcaero.cases.readers.record import WindowStats
    from tvcaero.settings.config import ReductionSettings

log = logging.getLogger(__name__)

#: Every reader, in the order they are asked whether they recognise a file.
READERS: tuple[ModuleType, ...] = (fluent_reports, fluent_tables, openfoam, su2)

#: The first words of the comment line that starts every file of the bundled example
#: (:mod:`tvcaero.example.table2`): its numbers are reconstructed from the paper's fits, not CFD.
#: The force-table reader skips any line outside a table; the report-file reader skips ``#`` lines
#: before the title.
RECONSTRUCTED_MARK = "# reconstructed CFD"

__all__ = [
    "READERS",
    "RECONSTRUCTED_MARK",
    "CaseLoads",
    "History",
    "Load",
    "Stated",
    "is_reconstructed",
    "read_case",
    "reader_of",
]


def read_case(exports: Sequence[str], settings: ReductionSettings, case: str) -> CaseLoads:
    """The record of one case from its export files (:func:`reader_of` picks each one's
    reader), with the histories' window means as loads (:func:`tvcaero.cases.convergence.check`)."""
    from tvcaero.cases.convergence import check

    files: dict[ModuleType, list[tuple[str, str]]] = {reader: [] for reader in READERS}
    reconstructed = False
    for path in sorted(exports):
        text = decode(Path(path).read_bytes(), path)
        files[reader_of(path, text, settings)].append((path, text))
        reconstructed |= is_reconstructed(text)
    loads: list[Load] = []
    histories: list[History] = []
    stated: list[Stated] = []
    for reader in reversed(READERS):  # the tables' loads first, as the reduction sums them
        readings = reader.read(files[reader], settings, case)
        loads.extend(readings.loads)
        histories.extend(readings.histories)
        stated.extend(readings.stated)
    statistics = {}
    if histories:
        statistics = check(histories, settings.convergence, settings.reference.length)
        loads.extend(_window_means(histories, statistics))
    return CaseLoads(tuple(loads), settings.half_domain, statistics, tuple(stated), reconstructed)


def is_reconstructed(text: str) -> bool:
    """Whether the file `text` starts with the comment line :data:`RECONSTRUCTED_MARK`."""
    return text.removeprefix("\ufeff").startswith(RECONSTRUCTED_MARK)


def reader_of(path: str, text: str, settings: ReductionSettings) -> ModuleType:
    """The reader of the file at `path` whose content is `text`: the report-file reader if the
    name matches ``exports.report_files.pattern``, the OpenFOAM reader if it is a dictionary of
    an OpenFOAM case, else the first that recognises it."""
    if fluent_reports.claims(path, settings):
        return fluent_reports
    if openfoam.claims(path, settings):  # a case's system/ dictionary, read as data
        return openfoam
    reader = next((r for r in READERS if r.recognises(text)), None)
    if reader is fluent_reports:
        raise fluent_reports.refuse_unclaimed(path, settings)
    if reader is None:
        tried = "; ".join(f"{r.NAME}: {r.LOOKS_FOR}" for r in READERS)
        raise ReductionError(
            f"{path}: no reader recognises this file ({tried}). List only the case's force "
            "and moment exports in the manifest, or write them again from the solver"
        )
    return reader


def _window_means(histories: list[History], stats: dict[str, WindowStats]) -> list[Load]:
    """Each history's window mean as a load (by name, so the order is the config's)."""
    loads = []
    for history in sorted(histories, key=lambda h: h.name):
        definition = history.definition
        direction = definition.direction or definition.wind_axis or definition.axis
        loads.append(
            Load(
                definition.kind,
                "scalar",
                (stats[history.name].mean,),
                direction,  # type: ignore[arg-type]
                definition.center,
                history.path,
                history.line,
            )
        )
    return loads
