"""The case record: what every reader makes of a case's files, and all the reduction reads.

A CFD source states a case's net loads as forces and moments in the export's coordinates, in
SI: a whole vector, or its component along a direction (a force) or about an axis (a moment),
moments about a stated centre. Each such number is a :class:`Load` that names the file and
line it came from. A quantity with a history (a report file's column) is a :class:`History`;
the reduction uses its window mean (:mod:`tvcaero.cases.convergence`). :class:`CaseLoads` is one
case's loads, whether they are half-domain values, and the window statistics.

The loads are kept as the files state them, not summed into one vector by each reader: the
reduction (:mod:`tvcaero.cases.reduce`) solves them once for every source, checks that they
determine the lift and drag, and that they agree, naming each load's file and line.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    import numpy as np

    from tvcaero.settings.config import ReportDefinition

Vector = tuple[float, float, float]
#: A wind axis, resolved at each case's α by the reduction.
WindAxis = Literal["wind_drag", "wind_lift"]

#: Relative disagreement allowed between tables of one case. Fluent prints 8 significant
#: digits and direction vectors with 6, so honest tables agree to about 1e-6.
CONSISTENCY_TOLERANCE = 1e-5


@dataclass(frozen=True)
class Load:
    """One net force [N] or moment [N·m] a file states, in the export's coordinates.

    `total` has three components (`form` ``vector``) or one (``scalar``): the force along
    `direction` (a unit vector, or a wind axis), or the moment about the unit vector
    `direction`. `center` [m] is a moment's centre. `line` is the 1-based line in `path` the
    value is printed under.
    """

    kind: Literal["force", "moment"]
    form: Literal["scalar", "vector"]
    total: tuple[float, ...]
    direction: Vector | WindAxis | None
    center: Vector | None
    path: str
    line: int

    @property
    def where(self) -> str:
        return f"{self.path}, line {self.line}"

    @property
    def what(self) -> str:
        """``global force table`` or ``force table with direction [x, y, z]`` (messages)."""
        if self.form == "vector":
            return f"global {self.kind} table"
        what = "direction" if self.kind == "force" else "axis"
        return f"{self.kind} table with {what} {list(self.direction)}"  # type: ignore[arg-type]


@dataclass(frozen=True, eq=False)
class History:
    """The values [N or N·m] of one quantity at each iteration or time step (`index`), as
    `definition` says what it measured; its column is named at `line` of `path`."""

    name: str
    definition: ReportDefinition
    index: np.ndarray
    values: np.ndarray
    path: str
    line: int


@dataclass(frozen=True)
class WindowStats:
    """Statistics of one quantity over its window, in SI (N or N·m)
    (:func:`tvcaero.cases.convergence.window_statistics`)."""

    name: str
    kind: str  # "force" or "moment"
    mean: float
    std: float
    drift: float
    first: float  # first iteration or time step of the window
    last: float
    samples: int
    history: tuple[float, ...]  # the window's values, for the convergence figure

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "kind": self.kind,
            "mean": self.mean,
            "std": self.std,
            "drift": self.drift,
            "first": self.first,
            "last": self.last,
            "samples": self.samples,
            "history": list(self.history),
        }


@dataclass(frozen=True)
class Stated:
    """A value of the flight state that a case's file states (an SU2 cfg's ``AOA``): the
    manifest's state must agree with it (:func:`tvcaero.cases.reduce.check_stated`). `name` is the
    :class:`~tvcaero.cases.reduce.FlightState` field (``alpha_deg``, ``mach``, ``pressure``,
    ``temperature``, ``gamma``), `source` what the file calls it; `line` is None where the
    value is the solver's default (the file does not set it)."""

    name: str
    value: float
    source: str
    path: str
    line: int | None


@dataclass(frozen=True)
class CaseLoads:
    """One case's loads from all its files (what the reduction takes): `loads`, whether they
    are of a half model cut at the symmetry plane (`half_domain`), and the window statistics
    of each history by name (empty without histories); `reconstructed`: a file is marked as
    reconstructed data, not CFD (:data:`tvcaero.cases.readers.dispatch.RECONSTRUCTED_MARK`)."""

    loads: tuple[Load, ...]
    half_domain: bool
    statistics: Mapping[str, WindowStats] = field(default_factory=dict)
    stated: tuple[Stated, ...] = ()
    reconstructed: bool = False


@dataclass(frozen=True)
class Readings:
    """What one reader read from its files of a case: loads, histories of loads, and the
    flight state the files state."""

    loads: tuple[Load, ...] = ()
    histories: tuple[History, ...] = ()
    stated: tuple[Stated, ...] = ()
