"""The reduced case as one typed object: :class:`CaseRecord`, what the reduction hands to the fit
and the products, and its JSON form, the items of ``build/cases.json`` (their JSON Schema is
``data/cases.schema.json``).

A record holds a case's state, loads and coefficients, its convergence verdict with the window
statistics of each report-file quantity, and where its numbers came from (the manifest's file,
the SHA-256 of its exports, the tables the loads were solved from). The iteration histories
behind the window statistics are not in it: only the convergence figure reads them, so they
go to a file of their own (:func:`write_histories`, ``build/histories.json``), and a sweep of
thousands of cases does not decode them to fit.
"""

from __future__ import annotations

import dataclasses
import functools
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tvcaero.cases.reduce import CaseResult, FlightState
from tvcaero.errors import TvcaeroError
from tvcaero.files import dumps_json, package_data, write_atomic

if TYPE_CHECKING:
    from tvcaero.cases.readers.record import WindowStats

#: The schema of ``build/cases.json`` (a list of :meth:`CaseRecord.to_json` objects).
SCHEMA = package_data("cases.schema.json")


@dataclass(frozen=True)
class WindowSummary:
    """One report-file quantity over the averaging window, in SI (N or N·m): the statistics of
    :class:`~tvcaero.cases.readers.record.WindowStats` without the history itself."""

    name: str
    kind: str  # "force" or "moment"
    mean: float
    std: float
    drift: float  # relative drift over the window (tvcaero.cases.convergence)
    first: float  # first iteration or time step of the window
    last: float
    samples: int

    @classmethod
    def of(cls, stats: WindowStats) -> WindowSummary:
        return cls(**{f.name: getattr(stats, f.name) for f in dataclasses.fields(cls)})


@dataclass(frozen=True)
class CaseRecord:
    """One reduced case.

    ``case`` and ``file`` name it as the manifest does now; ``sha256`` is that of its one
    export, or of the sorted (name, SHA-256) list of its files; ``state`` its freestream,
    ``loads`` its loads [N, N·m] and coefficients (:func:`tvcaero.cases.reduce.reduce_case`), with
    ``tables_used`` the tables they were solved from (``<file>, line N``, the file named as in
    its case); ``converged`` the verdict over ``convergence`` (empty for a case without
    report-file histories); ``reconstructed`` marks the example's data generated from the paper
    rather than computed by a solver."""

    case: str
    file: str
    sha256: str
    state: FlightState
    loads: CaseResult
    converged: bool
    convergence: Mapping[str, WindowSummary]
    reconstructed: bool

    def to_json(self) -> dict[str, Any]:
        """The record as one flat JSON object: ``case``, ``file``, ``sha256``, the state's and
        the loads' fields, ``converged``, ``convergence`` (quantity → statistics),
        ``reconstructed`` (the layout of ``data/cases.schema.json``)."""
        return {
            "case": self.case,
            "file": self.file,
            "sha256": self.sha256,
            **dataclasses.asdict(self.state),
            **{
                name: list(value) if name == "tables_used" else value
                for name, value in dataclasses.asdict(self.loads).items()
            },
            "converged": self.converged,
            "convergence": {
                name: dataclasses.asdict(summary) for name, summary in self.convergence.items()
            },
            "reconstructed": self.reconstructed,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> CaseRecord:
        """The record of :meth:`to_json`'s object (checked by :func:`read_records`)."""
        return cls(
            case=data["case"],
            file=data["file"],
            sha256=data["sha256"],
            state=FlightState(**_fields(FlightState, data)),
            loads=CaseResult(
                **{**_fields(CaseResult, data), "tables_used": tuple(data["tables_used"])}
            ),
            converged=data["converged"],
            convergence={
                name: WindowSummary(**summary) for name, summary in data["convergence"].items()
            },
            reconstructed=data["reconstructed"],
        )


def _fields(kind: type, data: Mapping[str, Any]) -> dict[str, Any]:
    return {f.name: data[f.name] for f in dataclasses.fields(kind)}


def write_records(path: str | Path, records: Sequence[CaseRecord]) -> None:
    """Write `records` as ``build/cases.json``: their compact JSON list, one line."""
    write_atomic(path, dumps_json([r.to_json() for r in records], compact=True))


def read_records(path: str | Path) -> list[CaseRecord]:
    """The records of a ``build/cases.json``, checked against its schema first; a file that
    does not match raises a :class:`~tvcaero.errors.TvcaeroError` naming the file, the record
    and what is wrong."""
    import fastjsonschema

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise TvcaeroError(
            f"{path}: cannot read the case records ({e}); run the workflow again"
        ) from None
    try:
        _schema_check()(data)
    except fastjsonschema.JsonSchemaValueException as e:
        raise TvcaeroError(
            f"{path}: the case records do not match data/cases.schema.json: {e.message} "
            "(data[i] is the record at index i); delete the file and run the workflow again"
        ) from None
    return [CaseRecord.from_json(item) for item in data]


@functools.cache
def _schema_check() -> Callable[[Any], Any]:
    """The check of ``data/cases.schema.json``, compiled to Python by fastjsonschema (a
    dependency of Snakemake's, through nbformat): the fit and the figures each read every
    record, and at 1,800 records it takes 0.015 s where jsonschema's validator took 0.45 s."""
    import fastjsonschema

    return fastjsonschema.compile(json.loads(SCHEMA.read_text(encoding="utf-8")))


def histories_of(stats: Mapping[str, WindowStats]) -> dict[str, dict[str, Any]]:
    """A case's window statistics with their histories (quantity → statistics), as
    ``build/histories.json`` holds them for the convergence figure."""
    return {name: s.as_dict() for name, s in sorted(stats.items())}


def write_histories(path: str | Path, histories: Mapping[str, Mapping[str, Any]]) -> None:
    """Write ``build/histories.json``: case → quantity → window statistics and history
    (:func:`histories_of`), for the cases with report-file histories."""
    write_atomic(path, dumps_json(histories, compact=True))


def has_histories(path: str | Path) -> bool:
    """Whether the ``build/histories.json`` at `path` holds any case, read from its first bytes
    (:func:`write_histories` writes compact JSON: no case is ``{}`` alone)."""
    with open(path, "rb") as handle:
        return handle.read(3) != b"{}\n"
